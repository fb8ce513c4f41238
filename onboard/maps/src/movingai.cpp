#include "polibot/maps/movingai.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace polibot::maps {
namespace {
[[noreturn]] void fail(const std::string& path, int line, const std::string& what) {
  throw std::runtime_error("MovingAI file '" + path + "' line " + std::to_string(line) + ": " +
                           what);
}

// A header dimension: one whole positive integer up to kMaxMovingAiSide, nothing after it.
bool read_dimension(std::istringstream& ss, int* out) {
  long long v = 0;
  if (!(ss >> v) || v <= 0 || v > kMaxMovingAiSide) return false;
  std::string rest;
  if (ss >> rest) return false;  // "8.5", "8 x"
  *out = static_cast<int>(v);
  return true;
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
        if (!read_dimension(ss, &m.height))
          fail(path, ln, "bad height (a whole number 1.." + std::to_string(kMaxMovingAiSide) + ")");
      } else if (key == "width") {
        if (!read_dimension(ss, &m.width))
          fail(path, ln, "bad width (a whole number 1.." + std::to_string(kMaxMovingAiSide) + ")");
      } else if (key == "map") {
        if (m.width <= 0 || m.height <= 0) fail(path, ln, "'map' before width/height");
        if (static_cast<int64_t>(m.width) * m.height > kMaxMovingAiCells)
          fail(path, ln,
               std::to_string(m.width) + "x" + std::to_string(m.height) +
                   " cells is more than the limit " + std::to_string(kMaxMovingAiCells));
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
    if (line.size() != static_cast<size_t>(m.width))
      fail(path, ln,
           "map line of " + std::to_string(line.size()) + " characters, width is " +
               std::to_string(m.width));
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
    if (s.map_width <= 0 || s.map_height <= 0 || s.map_width > kMaxMovingAiSide ||
        s.map_height > kMaxMovingAiSide)
      fail(path, ln, "bad map size");
    if (s.start_x < 0 || s.start_y < 0 || s.goal_x < 0 || s.goal_y < 0 ||
        s.start_x >= s.map_width || s.goal_x >= s.map_width || s.start_y >= s.map_height ||
        s.goal_y >= s.map_height)
      fail(path, ln,
           "start or goal outside the " + std::to_string(s.map_width) + "x" +
               std::to_string(s.map_height) + " map");
    if (!std::isfinite(s.optimal_length))
      fail(path, ln, "optimal length must be finite (negative: no path)");
    if (out.size() >= static_cast<size_t>(kMaxMovingAiScenarios))
      fail(path, ln, "more than " + std::to_string(kMaxMovingAiScenarios) + " scenarios");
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

}  // namespace polibot::maps
