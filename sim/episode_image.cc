#include "sim/episode_image.h"

#include <cairo.h>

#include <cmath>
#include <memory>
#include <string>
#include <vector>

namespace flotilla::sim {
namespace {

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

void Circle(cairo_t* cr, const View& v, Vec2 c, double r) {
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

// Draws the episode on a size x size surface.
void Draw(const ScenarioConfig& cfg, const Trajectory& t, const std::string& caption, int size,
          cairo_t* cr) {
  const double half = cfg.arena_half_width * 1.08;
  const View v{size / (2 * half), half, static_cast<double>(size)};
  cairo_set_source_rgb(cr, 0.93, 0.96, 1.0);
  cairo_paint(cr);
  const double hw = cfg.arena_half_width;
  cairo_set_source_rgb(cr, 0.2, 0.2, 0.3);
  cairo_set_line_width(cr, 2);
  cairo_rectangle(cr, v.X(-hw), v.Y(hw), 2 * hw * v.scale, 2 * hw * v.scale);
  cairo_stroke(cr);

  const WorldState& first = t.frames.front();
  for (const Vec2& target : first.targets) {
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
        const Vec2 p = t.frames[s].obstacles[o].pos;
        const bool placed = s == 0 || Distance(p, t.frames[s - 1].obstacles[o].pos) > jump;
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
      const Obstacle& ob = t.frames[shown[n]].obstacles[o];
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
    const WorldState& w = t.frames[last * q / 3];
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
      const Vec2 p = t.frames[s].pos[i];
      if (s == 0) {
        cairo_move_to(cr, v.X(p.x), v.Y(p.y));
      } else {
        cairo_line_to(cr, v.X(p.x), v.Y(p.y));
      }
    }
    cairo_stroke(cr);
  }
  // Collisions: a red cross at every USV involved.
  auto mark = [&](Vec2 p) {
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
    const WorldState& w = t.frames[s];
    for (int i = 0; i < w.num_usvs(); ++i) {
      for (int j = i + 1; j < w.num_usvs(); ++j) {
        if (Distance(w.pos[i], w.pos[j]) < 2 * cfg.usv_size) {
          mark(w.pos[i]);
          mark(w.pos[j]);
        }
      }
    }
  }
  cairo_stroke(cr);
  cairo_set_source_rgb(cr, 0.85, 0.0, 0.0);
  for (int s : t.obstacle_collision_steps) {
    const WorldState& w = t.frames[s];
    for (int i = 0; i < w.num_usvs(); ++i) {
      for (const Obstacle& o : w.obstacles) {
        if (Distance(w.pos[i], o.pos) < o.radius + cfg.usv_size) mark(w.pos[i]);
      }
    }
  }
  cairo_stroke(cr);
  // Caption.
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.15);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, 10, 18);
  cairo_show_text(cr, caption.c_str());
}

// A size x size image of the episode, drawn.
Result<Surface> Paint(const ScenarioConfig& cfg, const Trajectory& t, const std::string& caption,
                      int size) {
  if (t.frames.empty()) return Status::BadInput("no frame to draw: reset the env first");
  Surface surface(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, size, size));
  if (const cairo_status_t st = cairo_surface_status(surface.get()); st != CAIRO_STATUS_SUCCESS) {
    return Status::Error("size " + std::to_string(size) + ": cannot make the image (" +
                         cairo_status_to_string(st) + ")");
  }
  {
    const Context context(cairo_create(surface.get()));
    Draw(cfg, t, caption, size, context.get());
  }  // the drawing is finished before the surface is read
  cairo_surface_flush(surface.get());
  return surface;
}

}  // namespace

Status WriteEpisodePng(const ScenarioConfig& cfg, const Trajectory& t, const std::string& caption,
                       int size, const std::string& path) {
  Result<Surface> surface = Paint(cfg, t, caption, size);
  if (!surface.ok()) return surface.status();
  const cairo_status_t st = cairo_surface_write_to_png(surface.value().get(), path.c_str());
  if (st != CAIRO_STATUS_SUCCESS) {
    return Status::Io(path + ": cannot write PNG (" + cairo_status_to_string(st) + ")");
  }
  return Status::Ok();
}

Result<std::vector<uint8_t>> EpisodeRgb(const ScenarioConfig& cfg, const Trajectory& t,
                                        const std::string& caption, int size) {
  Result<Surface> surface = Paint(cfg, t, caption, size);
  if (!surface.ok()) return surface.status();
  cairo_surface_t* s = surface.value().get();
  const unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  std::vector<uint8_t> rgb(static_cast<size_t>(size) * size * 3);
  // ARGB32 is one native-endian 32-bit word per pixel; the background is opaque, so the
  // premultiplied colour is the colour.
  for (int y = 0; y < size; ++y) {
    const auto* row = reinterpret_cast<const uint32_t*>(data + static_cast<size_t>(y) * stride);
    for (int x = 0; x < size; ++x) {
      const uint32_t p = row[x];
      uint8_t* out = rgb.data() + (static_cast<size_t>(y) * size + x) * 3;
      out[0] = static_cast<uint8_t>(p >> 16);
      out[1] = static_cast<uint8_t>(p >> 8);
      out[2] = static_cast<uint8_t>(p);
    }
  }
  return rgb;
}

}  // namespace flotilla::sim
