// fusionmap view MAP_DIR --out map.html: the interactive 3D view of a map (cloud, trajectory, grid).
#include <spdlog/spdlog.h>

#include "app/commands.hpp"
#include "io/csv.hpp"
#include "viewer/map_viewer.hpp"

namespace fusionmap::app {

Runner add_view(CLI::App& app) {
  struct Opts {
    std::string dir, out;
    std::size_t max_points = 400000;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("MAP_DIR", o->dir, "A map directory of `fusionmap map` (cloud.ply, optimized.tum, grid.pgm + grid.yaml)")
      ->required();
  app.add_option("--max-points", o->max_points, "Decimate the cloud evenly to at most this many points (16 bytes each in the page)")
      ->capture_default_str();
  app.add_option("--out", o->out, "The HTML file to write (self-contained: three.js is inlined)")->required();
  return [o]() {
    const viewer::MapView v = viewer::load_map_dir(o->dir, o->max_points, o->dir);
    const std::string html = viewer::viewer_html({v}, "fusionmap map: " + o->dir);
    write_text_file(o->out, html);
    spdlog::info("wrote {} ({} points, {} trajectory, {} grid; {:.1f} MB)", o->out, v.points.size(),
                 v.trajectories.size(), v.grid.width > 0 ? "with the" : "no", html.size() / 1e6);
    return 0;
  };
}

}  // namespace fusionmap::app
