#include "viewer/map_viewer.hpp"

#include <fmt/format.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "eval/report.hpp"
#include "io/trajectory_io.hpp"
#include "mapping/ply.hpp"

namespace fusionmap::viewer {

namespace fs = std::filesystem;

namespace {

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(fmt::format("{}: cannot open", path));
  return std::string(std::istreambuf_iterator<char>(in), {});
}

template <class T>
std::string b64(const T* data, std::size_t n) {
  return base64(std::string(reinterpret_cast<const char*>(data), n * sizeof(T)));
}

/// map_server's PGM (P5, 8-bit) and its YAML (resolution, origin).
ViewGrid read_grid(const std::string& pgm_path, const std::string& yaml_path) {
  ViewGrid g;
  const std::string bytes = read_bytes(pgm_path);
  std::istringstream in(bytes);
  // The header's four tokens, with '#' comments between them.
  std::vector<std::string> tokens;
  while (tokens.size() < 4 && in) {
    in >> std::ws;
    if (in.peek() == '#') {
      std::string comment;
      std::getline(in, comment);
      continue;
    }
    std::string t;
    in >> t;
    tokens.push_back(t);
  }
  in.get();
  if (tokens.size() < 4) throw Error(fmt::format("{}: not a PGM (no complete header)", pgm_path));
  const std::string magic = tokens[0];
  int maxval = 0;
  try {
    g.width = std::stoi(tokens[1]);
    g.height = std::stoi(tokens[2]);
    maxval = std::stoi(tokens[3]);
  } catch (const std::exception&) {
    throw Error(fmt::format("{}: the PGM header's size is not numbers", pgm_path));
  }
  if (magic != "P5" || g.width <= 0 || g.height <= 0 || maxval != 255) {
    throw Error(fmt::format("{}: not an 8-bit binary PGM (P5)", pgm_path));
  }
  const auto offset = static_cast<std::size_t>(in.tellg());
  if (bytes.size() < offset + static_cast<std::size_t>(g.width) * g.height) {
    throw Error(fmt::format("{}: truncated ({} bytes for {}x{})", pgm_path, bytes.size(), g.width, g.height));
  }
  g.pgm.assign(bytes.begin() + static_cast<std::ptrdiff_t>(offset),
               bytes.begin() + static_cast<std::ptrdiff_t>(offset) + g.width * g.height);
  std::ifstream y(yaml_path);
  std::string line;
  while (std::getline(y, line)) {
    if (line.rfind("resolution:", 0) == 0) g.cell_size_m = std::stod(line.substr(11));
    if (line.rfind("origin:", 0) == 0) {
      const auto a = line.find('['), c = line.find(',');
      if (a != std::string::npos && c != std::string::npos) {
        g.origin_m = {std::stod(line.substr(a + 1, c - a - 1)), std::stod(line.substr(c + 1))};
      }
    }
  }
  return g;
}

std::string view_json(const MapView& v) {
  std::string t;
  for (std::size_t k = 0; k < v.trajectories.size(); ++k) {
    const ViewTrajectory& tr = v.trajectories[k];
    std::vector<float> xyz;
    for (const StampedPose& p : tr.poses) {
      xyz.push_back(static_cast<float>(p.p.x()));
      xyz.push_back(static_cast<float>(p.p.y()));
      xyz.push_back(static_cast<float>(p.p.z()) + 0.02f);
    }
    t += fmt::format("{}{{\"name\":\"{}\",\"colour\":\"{}\",\"xyz\":\"{}\"}}", k ? "," : "", tr.name, tr.colour,
                     b64(xyz.data(), xyz.size()));
  }
  std::string grid = "null";
  if (v.grid.width > 0) {
    grid = fmt::format("{{\"w\":{},\"h\":{},\"cell\":{},\"ox\":{},\"oy\":{},\"data\":\"{}\"}}", v.grid.width, v.grid.height,
                       v.grid.cell_size_m, v.grid.origin_m.x(), v.grid.origin_m.y(), b64(v.grid.pgm.data(), v.grid.pgm.size()));
  }
  return fmt::format("{{\"name\":\"{}\",\"n\":{},\"pos\":\"{}\",\"rgb\":\"{}\",\"trajs\":[{}],\"grid\":{}}}", v.name,
                     v.points.size(), b64(v.points.data(), v.points.size()), b64(v.rgb.data(), v.rgb.size()), t, grid);
}

// The page's script: builds each view's scene on demand, one renderer, orbit controls about the
// cloud's centre, z up (REP-103). Sets body[data-fm-status] to "rendered" after the first frame,
// or to the error, for headless checks.
const char* kScript = R"JS(
(function () {
  const root = document.getElementById('fm-viewer');
  window.addEventListener('error', function (e) { document.body.dataset.fmStatus = 'error: ' + e.message; });
  function bytes(s) { const b = atob(s); const u = new Uint8Array(b.length); for (let i = 0; i < b.length; i++) u[i] = b.charCodeAt(i); return u; }
  function floats(s) { return new Float32Array(bytes(s).buffer); }
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  const width = root.clientWidth || 900, height = Math.round(width * 0.6);
  renderer.setSize(width, height);
  renderer.setClearColor(0xf4f4f4);
  root.appendChild(renderer.domElement);
  const camera = new THREE.PerspectiveCamera(55, width / height, 0.05, 200);
  camera.up.set(0, 0, 1);
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  const scenes = [];
  function build(v) {
    const scene = new THREE.Scene();
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(floats(v.pos), 3));
    g.setAttribute('color', new THREE.BufferAttribute(bytes(v.rgb), 3, true));
    scene.add(new THREE.Points(g, new THREE.PointsMaterial({ size: 0.015, vertexColors: THREE.VertexColors })));
    for (const t of v.trajs) {
      const tg = new THREE.BufferGeometry();
      tg.setAttribute('position', new THREE.BufferAttribute(floats(t.xyz), 3));
      scene.add(new THREE.Line(tg, new THREE.LineBasicMaterial({ color: t.colour })));
    }
    if (v.grid) {
      const src = bytes(v.grid.data), w = v.grid.w, h = v.grid.h, rgba = new Uint8Array(w * h * 4);
      for (let r = 0; r < h; r++) for (let c = 0; c < w; c++) {
        const p = src[(h - 1 - r) * w + c], o = (r * w + c) * 4;  // PGM rows run from the top.
        const occ = p < 100, free = p > 250;
        rgba[o] = rgba[o + 1] = rgba[o + 2] = occ ? 30 : 235;
        rgba[o + 3] = occ ? 255 : (free ? 160 : 0);
      }
      const tex = new THREE.DataTexture(rgba, w, h, THREE.RGBAFormat);
      tex.needsUpdate = true;
      tex.magFilter = THREE.NearestFilter;
      const plane = new THREE.Mesh(new THREE.PlaneGeometry(w * v.grid.cell, h * v.grid.cell),
                                   new THREE.MeshBasicMaterial({ map: tex, transparent: true, side: THREE.DoubleSide }));
      plane.position.set(v.grid.ox + 0.5 * w * v.grid.cell, v.grid.oy + 0.5 * h * v.grid.cell, 0.002);
      scene.add(plane);
    }
    g.computeBoundingBox();
    const box = g.boundingBox, c = new THREE.Vector3(), s = new THREE.Vector3();
    box.getCenter(c);
    box.getSize(s);
    return { scene: scene, centre: c, size: Math.max(s.x, s.y, s.z, 1) };
  }
  let current = null;
  function show(i) {
    if (!scenes[i]) scenes[i] = build(FM_VIEWS[i]);
    current = scenes[i];
    controls.target.copy(current.centre);
    camera.position.set(current.centre.x - 0.9 * current.size, current.centre.y - 0.9 * current.size,
                        current.centre.z + 0.8 * current.size);
    controls.update();
  }
  const sel = document.getElementById('fm-select');
  if (sel) sel.addEventListener('change', function () { show(parseInt(sel.value)); });
  show(0);
  let first = true;
  (function loop() {
    requestAnimationFrame(loop);
    controls.update();
    renderer.render(current.scene, camera);
    if (first) { first = false; document.body.dataset.fmStatus = 'rendered'; }
  })();
})();
)JS";

}  // namespace

void decimate(MapView& v, std::size_t max_points) {
  if (max_points == 0 || v.points.size() <= max_points) return;
  const std::size_t step = (v.points.size() + max_points - 1) / max_points;
  std::size_t k = 0;
  for (std::size_t i = 0; i < v.points.size(); i += step, ++k) {
    v.points[k] = v.points[i];
    for (int c = 0; c < 3; ++c) v.rgb[3 * k + c] = v.rgb[3 * i + c];
  }
  v.points.resize(k);
  v.rgb.resize(3 * k);
}

MapView from_map(const std::string& name, const mapping::Cloud& cloud, std::vector<ViewTrajectory> trajectories,
                 const mapping::GlobalGrid* grid, std::size_t max_points) {
  MapView v;
  v.name = name;
  for (const mapping::ColouredPoint& p : cloud) {
    v.points.push_back(p.p);
    v.rgb.insert(v.rgb.end(), {p.r, p.g, p.b});
  }
  decimate(v, max_points);
  v.trajectories = std::move(trajectories);
  if (grid && grid->width > 0) {
    v.grid.cell_size_m = grid->cell_size_m;
    v.grid.origin_m = grid->origin_m;
    v.grid.width = grid->width;
    v.grid.height = grid->height;
    v.grid.pgm = mapping::map_server_values(*grid);
  }
  return v;
}

MapView load_map_dir(const std::string& dir, std::size_t max_points, const std::string& name) {
  MapView v;
  v.name = name;
  const fs::path d(dir);
  const mapping::Cloud cloud = mapping::read_ply((d / "cloud.ply").string());
  v.points.reserve(cloud.size());
  v.rgb.reserve(3 * cloud.size());
  for (const mapping::ColouredPoint& p : cloud) {
    v.points.push_back(p.p);
    v.rgb.insert(v.rgb.end(), {p.r, p.g, p.b});
  }
  decimate(v, max_points);
  if (fs::exists(d / "optimized.tum")) v.trajectories.push_back({"optimised", "#cc3333", read_tum((d / "optimized.tum").string())});
  if (fs::exists(d / "grid.pgm") && fs::exists(d / "grid.yaml")) {
    v.grid = read_grid((d / "grid.pgm").string(), (d / "grid.yaml").string());
  }
  return v;
}

std::string viewer_fragment(const std::vector<MapView>& views, const std::string& three_dir) {
  if (views.empty()) throw Error("viewer: no map to show");
  const fs::path three = fs::path(three_dir) / "build" / "three.min.js";
  const fs::path orbit = fs::path(three_dir) / "examples" / "js" / "controls" / "OrbitControls.js";
  if (!fs::exists(three) || !fs::exists(orbit)) {
    throw Error(fmt::format("viewer: {} or {} is missing (Debian's libjs-three; scripts/setup.sh installs it)",
                            three.string(), orbit.string()));
  }
  std::string h;
  if (views.size() > 1) {
    h += "<p>Map: <select id='fm-select'>";
    for (std::size_t i = 0; i < views.size(); ++i) h += fmt::format("<option value='{}'>{}</option>", i, views[i].name);
    h += "</select> (drag to orbit, scroll to zoom, right-drag to pan)</p>\n";
  } else {
    h += "<p>Drag to orbit, scroll to zoom, right-drag to pan.</p>\n";
  }
  h += "<div id='fm-viewer' style='width:100%;max-width:1000px'></div>\n";
  h += "<script>\n" + read_bytes(three.string()) + "\n</script>\n<script>\n" + read_bytes(orbit.string()) + "\n</script>\n";
  h += "<script>\nconst FM_VIEWS = [";
  for (std::size_t i = 0; i < views.size(); ++i) h += (i ? "," : "") + view_json(views[i]);
  h += "];\n" + std::string(kScript) + "</script>\n";
  return h;
}

std::string viewer_html(const std::vector<MapView>& views, const std::string& title, const std::string& three_dir) {
  return fmt::format("<!DOCTYPE html>\n<html><head><meta charset='utf-8'><title>{}</title><style>body{{font-family:sans-serif;"
                     "margin:1.5em;color:#222}}</style></head><body>\n<h1>{}</h1>\n{}</body></html>\n",
                     title, title, viewer_fragment(views, three_dir));
}

}  // namespace fusionmap::viewer
