#include "polibot/planner/movingai.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

namespace polibot::planner {
namespace {
[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error("MovingAI file '" + path + "' line " + std::to_string(line) + ": " +
                           what);
}
}  // namespace

MovingAiMap load_movingai_map(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("MovingAI map '" + path + "': cannot open");
  MovingAiMap m;
  std::string line;
  int ln = 0;
  bool in_map = false;
  int y = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!in_map) {
      std::istringstream ss(line);
      std::string key;
      ss >> key;
      if (key == "type" || key.empty()) continue;
      if (key == "height") {
        if (!(ss >> m.height) || m.height <= 0) fail(path, ln, "bad height");
      } else if (key == "width") {
        if (!(ss >> m.width) || m.width <= 0) fail(path, ln, "bad width");
      } else if (key == "map") {
        if (m.width <= 0 || m.height <= 0) fail(path, ln, "'map' before width/height");
        m.blocked.assign(static_cast<size_t>(m.width) * m.height, 1);
        in_map = true;
      } else {
        fail(path, ln, "unknown header key '" + key + "'");
      }
      continue;
    }
    if (y >= m.height) {
      if (line.empty()) continue;
      fail(path, ln, "more than " + std::to_string(m.height) + " map lines");
    }
    if (static_cast<int>(line.size()) < m.width)
      fail(path, ln, "map line shorter than width " + std::to_string(m.width));
    for (int x = 0; x < m.width; ++x) {
      const char ch = line[x];
      const bool passable = ch == '.' || ch == 'G' || ch == 'S';
      m.blocked[static_cast<size_t>(y) * m.width + x] = passable ? 0 : 1;
    }
    ++y;
  }
  if (!in_map) throw std::runtime_error("MovingAI map '" + path + "': no 'map' section");
  if (y != m.height)
    throw std::runtime_error("MovingAI map '" + path + "': " + std::to_string(y) +
                             " lines, header says " + std::to_string(m.height));
  return m;
}

void save_movingai_map(const MovingAiMap& m, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("MovingAI map '" + path + "': cannot write");
  out << "type octile\nheight " << m.height << "\nwidth " << m.width << "\nmap\n";
  for (int y = 0; y < m.height; ++y) {
    for (int x = 0; x < m.width; ++x) out << (m.is_blocked(x, y) ? '@' : '.');
    out << '\n';
  }
}

std::vector<MovingAiScenario> load_movingai_scen(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("MovingAI scenario '" + path + "': cannot open");
  std::vector<MovingAiScenario> out;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line.rfind("version", 0) == 0) continue;
    std::istringstream ss(line);
    MovingAiScenario s;
    if (!(ss >> s.bucket >> s.map_name >> s.map_width >> s.map_height >> s.start_x >> s.start_y >>
          s.goal_x >> s.goal_y >> s.optimal_length))
      fail(path, ln, "expected 9 fields: bucket map w h sx sy gx gy optimal");
    out.push_back(s);
  }
  return out;
}

std::vector<uint8_t> to_planner_grid(const MovingAiMap& m) {
  std::vector<uint8_t> g(m.blocked.size());
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      g[static_cast<size_t>(m.height - 1 - y) * m.width + x] = m.is_blocked(x, y) ? 1 : 0;
  return g;
}

}  // namespace polibot::planner
