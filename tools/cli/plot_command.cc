#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "common/log.h"
#include "common/subprocess.h"
#include "tools/cli/commands.h"
#include "tools/cli/learning_curve.h"

namespace flotilla::tools {
namespace {

struct PlotFlags {
  std::vector<std::string> curves;  // LABEL=RUN_DIR[,RUN_DIR...]
  std::string x = "actor_episodes";
  std::string y = "eval_success_rate";
  std::string out = "curve.png";
  std::string title;
  std::string ylabel;
  int points = 200;
  bool log_x = false;
  bool with_stages = false;
};

struct Curve {
  std::string label;
  std::vector<std::string> run_dirs;
};

Result<Curve> ParseCurve(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size()) {
    return Status::BadInput("--curve '" + spec + "': write LABEL=RUN_DIR[,RUN_DIR...]");
  }
  Curve c;
  c.label = spec.substr(0, eq);
  std::stringstream dirs(spec.substr(eq + 1));
  for (std::string d; std::getline(dirs, d, ',');) {
    if (!d.empty()) c.run_dirs.push_back(d);
  }
  return c;
}

// A gnuplot string literal (single quotes; a quote is doubled).
std::string Quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string Stem(const std::string& out) {
  const size_t dot = out.rfind('.');
  const size_t slash = out.rfind('/');
  return dot != std::string::npos && (slash == std::string::npos || dot > slash)
             ? out.substr(0, dot)
             : out;
}

const char* XLabel(const std::string& x) {
  if (x == "actor_episodes") return "episodes (all actors)";
  if (x == "wall_s") return "wall-clock time, s";
  if (x == "env_transitions") return "env transitions";
  if (x == "updates") return "learner updates";
  return nullptr;
}

// Reads every curve's runs, averages them, writes STEM.tsv (x, mean, low, high per curve,
// one gnuplot index each) and STEM.gp, and runs gnuplot to draw the PNG.
int RunPlot(const PlotFlags& f) {
  if (f.curves.empty()) return log::Fail(Status::BadInput("--curve: give at least one"));
  const std::string stem = Stem(f.out);
  std::ofstream tsv(stem + ".tsv");
  if (!tsv) return log::Fail(Status::Io(stem + ".tsv: cannot write"));
  std::vector<std::string> labels;
  const std::optional<YBounds> bounds = BoundsOfColumn(f.y);  // one y column for every curve
  for (const std::string& spec : f.curves) {
    Result<Curve> c = ParseCurve(spec);
    if (!c.ok()) return log::Fail(c.status());
    std::vector<RunSeries> runs;
    for (const std::string& dir : c.value().run_dirs) {
      Result<RunSeries> s = ReadRun(dir, f.x, f.y, f.with_stages);
      if (!s.ok()) return log::Fail(s.status());
      runs.push_back(std::move(s).value());
    }
    // A log axis starts at the first row with x > 0.
    if (f.log_x) {
      for (RunSeries& r : runs) {
        while (!r.x.empty() && r.x.front() <= 0) {
          r.x.erase(r.x.begin());
          r.y.erase(r.y.begin());
        }
      }
    }
    Result<std::vector<CurvePoint>> curve = MeanCurve(runs, f.points, f.log_x, bounds);
    if (!curve.ok()) return log::Fail(curve.status().Prefixed("--curve " + c.value().label + ": "));
    tsv << "# " << c.value().label << ": mean of " << runs.size() << " run(s) of " << f.y
        << " against " << f.x << ", 95% CI (Student t";
    if (bounds) tsv << ", clipped to [" << bounds->low << ", " << bounds->high << "]";
    tsv << ")\n# x\tmean\tlow\thigh\n";
    for (const CurvePoint& p : curve.value()) {
      tsv << p.x << "\t" << p.mean << "\t" << p.low << "\t" << p.high << "\n";
    }
    tsv << "\n\n";
    labels.push_back(c.value().label + " (" + std::to_string(runs.size()) + " seed" +
                     (runs.size() == 1 ? "" : "s") + ")");
  }
  tsv.close();
  std::ofstream gp(stem + ".gp");
  const char* xlabel = XLabel(f.x);
  gp << "set terminal pngcairo size 960,600 enhanced font 'DejaVu Sans,11'\n"
     << "set output " << Quote(f.out) << "\n"
     << "set title " << Quote(f.title.empty() ? f.y : f.title) << " noenhanced\n"
     << "set xlabel " << Quote(xlabel ? xlabel : f.x) << " noenhanced\n"
     << "set ylabel " << Quote(f.ylabel.empty() ? f.y : f.ylabel) << " noenhanced\n"
     << (f.log_x ? "set logscale x\n" : "")
     << "set key bottom right noenhanced\nset grid\nset style fill transparent solid 0.2 "
        "noborder\nplot ";
  for (size_t i = 0; i < labels.size(); ++i) {
    const std::string data = Quote(stem + ".tsv");
    gp << (i ? ", \\\n     " : "") << data << " index " << i << " using 1:3:4 with filledcurves lc "
       << i + 1 << " notitle, " << data << " index " << i << " using 1:2 with lines lw 2 lc "
       << i + 1 << " title " << Quote(labels[i]);
  }
  gp << "\n";
  gp.close();
  if (access("/usr/bin/gnuplot", X_OK) != 0) {
    return log::Fail(Status::Error("gnuplot not found: apt-get install gnuplot-nox (" + stem +
                                   ".gp and .tsv are written)"));
  }
  auto plot = Subprocess::Spawn({"/usr/bin/gnuplot", stem + ".gp"}, /*capture_stdout=*/false);
  if (!plot.ok()) return log::Fail(plot.status());
  if (int rc = plot.value().Wait(); rc != 0) {
    return log::Fail(Status::Io("gnuplot " + stem + ".gp failed (exit " + std::to_string(rc) +
                                ") writing " + f.out));
  }
  std::printf("%s (data %s.tsv, script %s.gp)\n", f.out.c_str(), stem.c_str(), stem.c_str());
  return kExitOk;
}

}  // namespace

void AddPlotCommand(CLI::App& app, int* exit_code) {
  auto f = std::make_shared<PlotFlags>();
  CLI::App* cmd = app.add_subcommand(
      "plot",
      "Draw learning curves from runs' metrics.csv with gnuplot: one line per curve, the mean "
      "over its runs (training seeds) with a 95% confidence band (clipped to [0, 1] for a share "
      "column: *_rate, *_share)");
  cmd->add_option("--curve", f->curves,
                  "LABEL=RUN_DIR[,RUN_DIR...]: one curve, averaged over its runs (repeat for "
                  "more curves, e.g. one per algorithm or per K)")
      ->required();
  cmd->add_option("--x", f->x, "x column: actor_episodes, wall_s, env_transitions or updates")
      ->capture_default_str()
      ->check(CLI::IsMember({"actor_episodes", "wall_s", "env_transitions", "updates"}));
  cmd->add_option("--y", f->y, "y column of metrics.csv (e.g. eval_mean_return)")
      ->capture_default_str();
  cmd->add_option("--out", f->out, "PNG to write (STEM.tsv and STEM.gp go beside it)")
      ->capture_default_str();
  cmd->add_option("--title", f->title, "figure title (default: the y column)");
  cmd->add_option("--ylabel", f->ylabel, "y axis label (default: the y column)");
  cmd->add_option("--points", f->points, "x values the runs are interpolated onto")
      ->capture_default_str()
      ->check(CLI::Range(2, 100000));
  cmd->add_flag("--logx", f->log_x, "logarithmic x axis (runs whose x ranges differ by decades)");
  cmd->add_flag("--with-stages", f->with_stages,
                "include a curriculum's earlier stages (RUN_DIR/stage-N-*) as rows, not only "
                "as the x offset where the final scenario starts");
  cmd->callback([f, exit_code] { *exit_code = RunPlot(*f); });
}

}  // namespace flotilla::tools
