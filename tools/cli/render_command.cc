#include <cairo.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "common/log.h"
#include "sim/scenario.h"
#include "tools/cli/commands.h"
#include "tools/cli/controller_flag.h"
#include "tools/cli/trajectory.h"

namespace flotilla::tools {
namespace {

struct RenderFlags {
  ControllerFlags which;
  std::string out = "traj.png";
  int size = 800;
};

// Owners of the Cairo objects, so every return path releases them.
struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};
using Surface = std::unique_ptr<cairo_surface_t, SurfaceDeleter>;
using Context = std::unique_ptr<cairo_t, ContextDeleter>;

// Maps arena metres to pixels (y up, as in the paper's figures).
struct View {
  double scale, half, px;
  double X(double x) const { return (x + half) * scale; }
  double Y(double y) const { return px - (y + half) * scale; }
};

void Circle(cairo_t* cr, const View& v, sim::Vec2 c, double r) {
  cairo_new_sub_path(cr);
  cairo_arc(cr, v.X(c.x), v.Y(c.y), r * v.scale, 0, 2 * M_PI);
}

void Color(cairo_t* cr, int usv, double alpha) {
  static const double kPalette[][3] = {{0.12, 0.47, 0.71}, {0.84, 0.15, 0.16}, {0.17, 0.63, 0.17},
                                       {0.58, 0.40, 0.74}, {1.00, 0.50, 0.05}, {0.55, 0.34, 0.29},
                                       {0.89, 0.47, 0.76}, {0.50, 0.50, 0.50}};
  const double* c = kPalette[usv % 8];
  cairo_set_source_rgba(cr, c[0], c[1], c[2], alpha);
}

// Draws the episode like the paper's Figure 7: arena, obstacles with threat radius, targets,
// paths, communication links at a few instants, collisions marked.
Status Draw(const sim::ScenarioConfig& cfg, const Trajectory& t, const RenderFlags& f) {
  const double half = cfg.arena_half_width * 1.08;
  const View v{f.size / (2 * half), half, static_cast<double>(f.size)};
  const Surface surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, f.size, f.size));
  if (const cairo_status_t st = cairo_surface_status(surface.get()); st != CAIRO_STATUS_SUCCESS) {
    return Status::Error("--size " + std::to_string(f.size) + ": cannot make the image (" +
                         cairo_status_to_string(st) + ")");
  }
  Context context(cairo_create(surface.get()));
  cairo_t* cr = context.get();
  cairo_set_source_rgb(cr, 0.93, 0.96, 1.0);
  cairo_paint(cr);
  const double hw = cfg.arena_half_width;
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.3);
  cairo_set_line_width(cr, 2);
  cairo_rectangle(cr, v.X(-hw), v.Y(hw), 2 * hw * v.scale, 2 * hw * v.scale);
  cairo_stroke(cr);

  const sim::WorldState& first = t.frames.front();
  for (const sim::Vec2& target : first.targets) {
    cairo_set_source_rgba(cr, 0.1, 0.7, 0.3, 0.25);
    Circle(cr, v, target, cfg.target_size);
    cairo_fill_preserve(cr);
    cairo_set_source_rgba(cr, 0.1, 0.5, 0.2, 0.9);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
  }
  // Obstacles: static dark, dynamic orange; the dashed ring is the critical (threat) radius.
  const double dash[] = {6.0, 4.0};
  // A dynamic obstacle is drawn faint where each of its placements began and solid where the
  // episode ended; its drift is a faint line, broken where it was relocated.
  const double jump = 2.0 * cfg.dt * std::max(cfg.drift_speed, 0.01f);
  for (size_t o = 0; o < first.obstacles.size(); ++o) {
    const bool dynamic = first.obstacles[o].dynamic;
    std::vector<size_t> shown = {dynamic ? t.frames.size() - 1 : 0};
    if (dynamic) {
      cairo_set_source_rgba(cr, 0.9, 0.5, 0.1, 0.45);
      cairo_set_line_width(cr, 1);
      for (size_t s = 0; s < t.frames.size(); ++s) {
        const sim::Vec2 p = t.frames[s].obstacles[o].pos;
        const bool placed = s == 0 || sim::Distance(p, t.frames[s - 1].obstacles[o].pos) > jump;
        if (placed) {
          if (s + 1 < t.frames.size()) shown.push_back(s);
          cairo_move_to(cr, v.X(p.x), v.Y(p.y));
        } else {
          cairo_line_to(cr, v.X(p.x), v.Y(p.y));
        }
      }
      cairo_stroke(cr);
    }
    for (size_t n = 0; n < shown.size(); ++n) {
      const sim::Obstacle& ob = t.frames[shown[n]].obstacles[o];
      const double alpha = n == 0 ? 0.6 : 0.18;
      if (dynamic) {
        cairo_set_source_rgba(cr, 0.95, 0.55, 0.15, alpha);
      } else {
        cairo_set_source_rgba(cr, 0.3, 0.3, 0.35, 0.7);
      }
      Circle(cr, v, ob.pos, ob.radius);
      cairo_fill(cr);
      cairo_set_dash(cr, dash, 2, 0);
      cairo_set_line_width(cr, 1);
      cairo_set_source_rgba(cr, 0.6, 0.1, 0.1, n == 0 ? 0.6 : 0.25);
      Circle(cr, v, ob.pos, ob.radius + cfg.usv_size + cfg.sigma);
      cairo_stroke(cr);
      cairo_set_dash(cr, nullptr, 0, 0);
    }
  }
  // Communication links at four instants.
  const int last = static_cast<int>(t.frames.size()) - 1;
  for (int q = 0; q <= 3; ++q) {
    const sim::WorldState& w = t.frames[last * q / 3];
    cairo_set_source_rgba(cr, 0.3, 0.3, 0.3, 0.45);
    cairo_set_line_width(cr, 1);
    cairo_set_dash(cr, dash, 2, 0);
    for (int i = 0; i < w.num_usvs(); ++i) {
      for (int j = i + 1; j < w.num_usvs(); ++j) {
        if ((w.graph.adjacency[i] >> j) & 1u) {
          cairo_move_to(cr, v.X(w.pos[i].x), v.Y(w.pos[i].y));
          cairo_line_to(cr, v.X(w.pos[j].x), v.Y(w.pos[j].y));
        }
      }
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0);
    for (int i = 0; i < w.num_usvs(); ++i) {
      Color(cr, i, 0.35 + 0.2 * q);
      Circle(cr, v, w.pos[i], cfg.usv_size);
      cairo_fill(cr);
    }
  }
  // Paths.
  for (int i = 0; i < first.num_usvs(); ++i) {
    Color(cr, i, 0.95);
    cairo_set_line_width(cr, 2);
    for (size_t s = 0; s < t.frames.size(); ++s) {
      const sim::Vec2 p = t.frames[s].pos[i];
      if (s == 0) {
        cairo_move_to(cr, v.X(p.x), v.Y(p.y));
      } else {
        cairo_line_to(cr, v.X(p.x), v.Y(p.y));
      }
    }
    cairo_stroke(cr);
  }
  // Collisions: a red cross at every USV involved.
  auto mark = [&](sim::Vec2 p) {
    const double r = 7;
    cairo_move_to(cr, v.X(p.x) - r, v.Y(p.y) - r);
    cairo_line_to(cr, v.X(p.x) + r, v.Y(p.y) + r);
    cairo_move_to(cr, v.X(p.x) - r, v.Y(p.y) + r);
    cairo_line_to(cr, v.X(p.x) + r, v.Y(p.y) - r);
  };
  // USV-USV contacts magenta, USV-obstacle contacts red.
  cairo_set_line_width(cr, 2.5);
  cairo_set_source_rgb(cr, 0.8, 0.0, 0.8);
  for (int s : t.usv_collision_steps) {
    const sim::WorldState& w = t.frames[s];
    for (int i = 0; i < w.num_usvs(); ++i) {
      for (int j = i + 1; j < w.num_usvs(); ++j) {
        if (sim::Distance(w.pos[i], w.pos[j]) < 2 * cfg.usv_size) {
          mark(w.pos[i]);
          mark(w.pos[j]);
        }
      }
    }
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.85, 0.0, 0.0);
  for (int s : t.obstacle_collision_steps) {
    const sim::WorldState& w = t.frames[s];
    for (int i = 0; i < w.num_usvs(); ++i) {
      for (const sim::Obstacle& o : w.obstacles) {
        if (sim::Distance(w.pos[i], o.pos) < o.radius + cfg.usv_size) mark(w.pos[i]);
      }
    }
  }
  cairo_stroke(cr);
  // Caption.
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.15);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 14);
  const std::string caption =
      cfg.name + "  controller " + (f.which.policies.empty() ? f.which.controller : "policy") +
      "  seed " + std::to_string(f.which.seed) + "  steps " + std::to_string(last) +
      (t.success ? "  success" : "  not solved") + "  USV contact steps " +
      std::to_string(t.usv_collision_steps.size()) + "  obstacle contact steps " +
      std::to_string(t.obstacle_collision_steps.size());
  cairo_move_to(cr, 10, 18);
  cairo_show_text(cr, caption.c_str());

  context.reset();  // finishes the drawing before the surface is written
  const cairo_status_t st = cairo_surface_write_to_png(surface.get(), f.out.c_str());
  if (st != CAIRO_STATUS_SUCCESS) {
    return Status::Error(f.out + ": cannot write PNG (" + cairo_status_to_string(st) + ")");
  }
  return Status::Ok();
}

int RunRender(const RenderFlags& f) {
  Result<ControlledScenario> loaded = LoadControlled(f.which);
  if (!loaded.ok()) return log::Fail(loaded.status());
  ControlledScenario* setup = &loaded.value();
  const sim::ScenarioConfig& scenario = setup->scenario;
  const Trajectory t = RecordEpisode(scenario, *setup->controller, f.which.seed);
  if (Status s = Draw(scenario, t, f); !s.ok()) {
    return log::Fail(s);
  }
  std::cout << "wrote " << f.out << " (" << t.frames.size() - 1 << " steps, "
            << (t.success ? "success" : "not solved") << ")\n";
  return kExitOk;
}

}  // namespace

void AddRenderCommand(CLI::App& app, int* exit_code) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* cmd = app.add_subcommand("render", "Draw one episode's trajectories to a PNG");
  AddControllerFlags(cmd, &flags->which, "episode seed", /*max_policies=*/1);
  cmd->add_option("--out", flags->out, "output PNG")->capture_default_str();
  cmd->add_option("--size", flags->size, "image width and height, pixels")
      ->capture_default_str()
      ->check(CLI::Range(100, 8000));
  cmd->callback([flags, exit_code] { *exit_code = RunRender(*flags); });
}

}  // namespace flotilla::tools
