#include "eval/report.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/csv.hpp"

namespace fusionmap {

namespace fs = std::filesystem;

std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8) | uint8_t(in[i + 2]);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == in.size()) {
    const uint32_t v = uint8_t(in[i]) << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const uint32_t v = (uint8_t(in[i]) << 16) | (uint8_t(in[i + 1]) << 8);
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Gnuplot-safe label.
std::string label(const std::string& s) {
  std::string r;
  for (char c : s) r += (c == '"' || c == '\\' || c == '_') ? ' ' : c;
  return r;
}

void write_data(const fs::path& dir, const std::vector<EstimateReport>& est) {
  const Trajectory& gt = est.front().ate.gt_matched;
  fmt::memory_buffer g;
  for (const auto& p : gt) fmt::format_to(std::back_inserter(g), "{:.6f} {:.6f} {:.6f}\n", p.t, p.p.x(), p.p.y());
  write_text_file((dir / "gt.dat").string(), fmt::to_string(g));
  for (std::size_t k = 0; k < est.size(); ++k) {
    fmt::memory_buffer b;
    const AteResult& a = est[k].ate;
    for (std::size_t i = 0; i < a.t.size(); ++i) {
      const auto& e = a.error_vectors_m[i];
      fmt::format_to(std::back_inserter(b), "{:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f} {:.6f}\n", a.t[i],
                     a.est_aligned[i].p.x(), a.est_aligned[i].p.y(), a.translation_errors_m[i], e.x(), e.y(), e.z());
    }
    write_text_file((dir / fmt::format("est{}.dat", k)).string(), fmt::to_string(b));
    fmt::memory_buffer s;
    for (std::size_t j = 0; j < est[k].segments.size(); ++j) {
      for (double v : est[k].segments[j].translation_errors_m) fmt::format_to(std::back_inserter(s), "{} {:.6f}\n", j, v);
    }
    write_text_file((dir / fmt::format("seg{}.dat", k)).string(), fmt::to_string(s));
  }
  fmt::memory_buffer bars;
  for (std::size_t k = 0; k < est.size(); ++k) {
    fmt::format_to(std::back_inserter(bars), "{} \"{}\" {:.6f}\n", k, label(est[k].name), est[k].ate.translation_m.mean);
  }
  write_text_file((dir / "ate.dat").string(), fmt::to_string(bars));
}

/// The gnuplot commands of one plot (after the terminal and output lines).
std::vector<std::pair<std::string, std::string>> plot_scripts(const std::vector<EstimateReport>& est) {
  std::vector<std::pair<std::string, std::string>> p;
  std::string top = "set title 'Top view (aligned)'\nset xlabel 'x [m]'\nset ylabel 'y [m]'\nset size ratio -1\nset grid\n"
                    "plot 'gt.dat' u 2:3 w l lw 2 lc rgb 'black' t 'ground truth'";
  std::string err = "set title 'Position error over time'\nset xlabel 't [s]'\nset ylabel 'error [m]'\nset grid\nplot ";
  std::string axes = "set multiplot layout 3,1 title 'Per-axis error (estimate - ground truth)'\nset grid\n";
  for (std::size_t k = 0; k < est.size(); ++k) {
    top += fmt::format(", 'est{}.dat' u 2:3 w l lw 1.5 t '{}'", k, label(est[k].name));
    err += fmt::format("{}'est{}.dat' u 1:4 w l lw 1.5 t '{}'", k ? ", " : "", k, label(est[k].name));
  }
  for (int axis = 0; axis < 3; ++axis) {
    axes += fmt::format("set ylabel '{} [m]'\n{}plot ", "xyz"[axis], axis == 2 ? "set xlabel 't [s]'\n" : "");
    for (std::size_t k = 0; k < est.size(); ++k) {
      axes += fmt::format("{}'est{}.dat' u 1:{} w l t '{}'", k ? ", " : "", k, 5 + axis, label(est[k].name));
    }
    axes += "\n";
  }
  axes += "unset multiplot";
  p.push_back({"trajectories_top", top});
  p.push_back({"error_over_time", err});
  p.push_back({"error_per_axis", axes});
  p.push_back({"ate_bars",
               "set title 'ATE (mean Euclidean error)'\nset ylabel 'ATE [m]'\nset style fill solid 0.6\nset boxwidth 0.6\n"
               "set grid y\nset yrange [0:*]\nplot 'ate.dat' u 1:3:xtic(2) w boxes lc rgb '#4477aa' notitle"});
  bool any_segments = false;
  for (const auto& e : est) any_segments |= !e.segments.empty();
  if (any_segments) {
    std::string box = "set title 'Relative error over sub-trajectory lengths'\nset ylabel 'end-point error [m]'\n"
                      "set style data boxplot\nset style boxplot nooutliers\nset style fill solid 0.3\nset grid y\nset xtics (";
    const auto& segs = est.front().segments;
    for (std::size_t j = 0; j < segs.size(); ++j) box += fmt::format("{}'{:.1f} m' {}", j ? ", " : "", segs[j].length_m, j);
    box += ")\nplot ";
    const double w = 0.8 / static_cast<double>(est.size());
    for (std::size_t k = 0; k < est.size(); ++k) {
      box += fmt::format("{}'seg{}.dat' u ($1 + {:.3f}):2:({:.3f}):1 t '{}'", k ? ", " : "", k,
                         (static_cast<double>(k) - 0.5 * (est.size() - 1)) * w, w * 0.9, label(est[k].name));
    }
    p.push_back({"segment_errors", box});
  }
  return p;
}

std::string stats_row(const std::string& name, std::size_t matched, const ErrorStats& s) {
  return fmt::format("<tr><td>{}</td><td>{}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}</td><td>{:.4f}"
                     "</td><td>{:.4f}</td><td>{:.6f}</td></tr>\n",
                     name, matched, s.mean, s.rmse, s.median, s.std, s.min, s.max, s.sse);
}

}  // namespace

void run_gnuplot(const std::string& dir_path, const std::string& name, const std::string& body, const std::string& terminal,
                 const std::string& ext) {
  const fs::path dir(dir_path);
  const std::string script = fmt::format("set terminal {}\nset output '{}.{}'\nset key top left opaque box\n{}\n", terminal,
                                         name, ext, body);
  const fs::path sp = dir / (name + "." + ext + ".gp");
  write_text_file(sp.string(), script);
  const std::string cmd = fmt::format("cd '{}' && gnuplot '{}' > '{}.log' 2>&1", dir.string(), sp.filename().string(),
                                      sp.filename().string());
  const int rc = std::system(cmd.c_str());
  if (rc != 0) {
    throw Error(fmt::format("gnuplot failed on {} (exit {}; is gnuplot-nox installed? see {}.log)", sp.string(), rc,
                            sp.string()));
  }
}

ReportFiles write_report(const std::string& out_dir, const std::string& title, const std::vector<EstimateReport>& est) {
  if (est.empty()) throw Error("report: nothing to report");
  const fs::path dir = fs::path(out_dir) / "plots";
  fs::create_directories(dir);
  write_data(dir, est);
  ReportFiles files;
  const auto scripts = plot_scripts(est);
  for (const auto& [name, body] : scripts) {
    run_gnuplot(dir.string(), name, body, "pngcairo size 1000,700 font 'sans,11'", "png");
    run_gnuplot(dir.string(), name, body, "svg size 1000,700 dynamic", "svg");
    files.png.push_back((dir / (name + ".png")).string());
    files.svg.push_back((dir / (name + ".svg")).string());
  }
  std::string h = fmt::format(
      "<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{0}</title>\n<style>body{{font-family:sans-serif;"
      "margin:2em;color:#222}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:4px 8px;"
      "text-align:right}}th{{background:#eee}}td:first-child{{text-align:left}}img{{max-width:100%;border:1px solid #ddd;"
      "margin:0.5em 0}}</style></head><body>\n<h1>{0}</h1>\n",
      title);
  h += "<h2>Absolute trajectory error (translation, m)</h2>\n<p>The paper's ATE is the mean. The alignment applied "
       "to each estimate is listed below the tables.</p>\n";
  h += "<table><tr><th>estimate</th><th>matched</th><th>mean</th><th>rmse</th><th>median</th><th>std</th><th>min</th>"
       "<th>max</th><th>sse</th></tr>\n";
  for (const auto& e : est) h += stats_row(e.name, e.ate.matched, e.ate.translation_m);
  h += "</table>\n<h2>Rotation error (deg)</h2>\n<table><tr><th>estimate</th><th>matched</th><th>mean</th><th>rmse</th>"
       "<th>median</th><th>std</th><th>min</th><th>max</th><th>sse</th></tr>\n";
  for (const auto& e : est) h += stats_row(e.name, e.ate.matched, e.ate.rotation_deg);
  h += "</table>\n<h2>Relative pose error (translation, m)</h2>\n<table><tr><th>estimate</th><th>pairs</th><th>mean</th>"
       "<th>rmse</th><th>median</th><th>std</th><th>min</th><th>max</th><th>sse</th></tr>\n";
  for (const auto& e : est) h += stats_row(e.name, e.rpe.pairs, e.rpe.translation_m);
  h += "</table>\n";
  for (const auto& e : est) {
    h += fmt::format("<p><b>{}</b>: scale {:.6f}, t = [{:.4f}, {:.4f}, {:.4f}] m</p>\n", e.name, e.ate.alignment.scale,
                     e.ate.alignment.t.x(), e.ate.alignment.t.y(), e.ate.alignment.t.z());
    if (e.stationary) {
      const StationaryStats& s = *e.stationary;
      h += fmt::format("<p>At rest: std x {:.2f} / y {:.2f} mm, peak-to-peak x {:.2f} / y {:.2f} mm, drift x {:.3f} / "
                       "y {:.3f} mm/s, largest jump {:.2f} mm at {:.2f} s.</p>\n",
                       s.std_m.x() * 1e3, s.std_m.y() * 1e3, s.peak_to_peak_m.x() * 1e3, s.peak_to_peak_m.y() * 1e3,
                       s.drift_mps.x() * 1e3, s.drift_mps.y() * 1e3, s.max_jump_m * 1e3, s.max_jump_t);
    }
  }
  h += "<h2>Plots</h2>\n";
  for (const auto& png : files.png) {
    h += fmt::format("<img alt='{}' src='data:image/png;base64,{}'>\n", fs::path(png).stem().string(), base64(read_all(png)));
  }
  h += "</body></html>\n";
  files.html = (fs::path(out_dir) / "report.html").string();
  write_text_file(files.html, h);
  return files;
}

}  // namespace fusionmap
