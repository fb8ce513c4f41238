#include "polibot/maps/terrain_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace polibot::maps {

Dtm downsample(const Dtm& in, int factor) {
  if (factor < 1) throw std::runtime_error("downsample: factor must be >= 1");
  if (factor == 1) return in;
  Dtm out;
  out.resize(in.rows / factor, in.cols / factor, in.resolution_m * factor);
  if (out.rows < 3 || out.cols < 3) throw std::runtime_error("downsample: result smaller than 3x3");
  out.geo_x0 = in.geo_x0;
  out.geo_y0 = in.geo_y0;
  out.projection_wkt = in.projection_wkt;
  const bool has_mat = in.material.size() == in.height_m.size();
  for (int r = 0; r < out.rows; ++r)
    for (int c = 0; c < out.cols; ++c) {
      double sum = 0;
      int n = 0;
      int8_t mat = kMaterialUnknown;
      for (int dr = 0; dr < factor; ++dr)
        for (int dc = 0; dc < factor; ++dc) {
          const size_t i = in.index(r * factor + dr, c * factor + dc);
          if (!in.known.empty() && !in.known[i]) continue;
          sum += in.height_m[i];
          ++n;
          if (has_mat) mat = std::max(mat, in.material[i]);
        }
      const size_t o = out.index(r, c);
      out.known[o] = n > 0;
      out.height_m[o] =
          n > 0 ? static_cast<float>(sum / n) : std::numeric_limits<float>::quiet_NaN();
      out.material[o] = mat;
    }
  return out;
}

SlopeMap compute_slope(const Dtm& dtm) {
  SlopeMap s;
  s.rows = dtm.rows;
  s.cols = dtm.cols;
  const size_t n = static_cast<size_t>(dtm.rows) * dtm.cols;
  s.slx.assign(n, 0.f);
  s.sly.assign(n, 0.f);
  s.sl.assign(n, 0.f);
  const double a = dtm.resolution_m;  // grid spacing, Eqs. 3.45-3.46
  auto ok = [&](int r, int c) {
    return dtm.in_bounds(r, c) && (dtm.known.empty() || dtm.known[dtm.index(r, c)]);
  };
  auto z = [&](int r, int c) { return static_cast<double>(dtm.height_m[dtm.index(r, c)]); };
  for (int r = 0; r < dtm.rows; ++r)
    for (int c = 0; c < dtm.cols; ++c) {
      if (!ok(r, c)) continue;
      double gx = 0, gy = 0;
      // SlX (Eq. 3.45): the thesis's i runs along X (columns here).
      if (ok(r, c + 1) && ok(r, c - 1))
        gx = (z(r, c + 1) - z(r, c - 1)) / (2 * a);
      else if (ok(r, c + 1))
        gx = (z(r, c + 1) - z(r, c)) / a;
      else if (ok(r, c - 1))
        gx = (z(r, c) - z(r, c - 1)) / a;
      // SlY (Eq. 3.46)
      if (ok(r + 1, c) && ok(r - 1, c))
        gy = (z(r + 1, c) - z(r - 1, c)) / (2 * a);
      else if (ok(r + 1, c))
        gy = (z(r + 1, c) - z(r, c)) / a;
      else if (ok(r - 1, c))
        gy = (z(r, c) - z(r - 1, c)) / a;
      const size_t i = dtm.index(r, c);
      s.slx[i] = static_cast<float>(gx);
      s.sly[i] = static_cast<float>(gy);
      s.sl[i] = static_cast<float>(std::sqrt(gx * gx + gy * gy));  // Sl, Eq. 3.44
    }
  return s;
}

std::vector<uint8_t> obstacle_map(const Dtm& dtm, const SlopeMap& slope, double alpha_rad) {
  const double limit = std::tan(alpha_rad);  // Eq. 3.47
  std::vector<uint8_t> obs(slope.sl.size(), 0);
  for (size_t i = 0; i < obs.size(); ++i) {
    const bool unknown = !dtm.known.empty() && !dtm.known[i];
    obs[i] = (unknown || slope.sl[i] > limit) ? 1 : 0;
  }
  return obs;
}

int label_components(const std::vector<uint8_t>& obstacle, int rows, int cols,
                     std::vector<int32_t>* labels, std::vector<int32_t>* work) {
  labels->assign(static_cast<size_t>(rows) * cols, -1);
  std::vector<int32_t> local;
  if (!work) local.reserve(1024);
  std::vector<int32_t>& stack = work ? *work : local;
  stack.clear();
  int n = 0;
  auto free_at = [&](int r, int c) {
    return r >= 0 && c >= 0 && r < rows && c < cols && !obstacle[static_cast<size_t>(r) * cols + c];
  };
  for (int r0 = 0; r0 < rows; ++r0)
    for (int c0 = 0; c0 < cols; ++c0) {
      const size_t i0 = static_cast<size_t>(r0) * cols + c0;
      if (obstacle[i0] || (*labels)[i0] >= 0) continue;
      (*labels)[i0] = n;
      stack.push_back(static_cast<int32_t>(i0));
      while (!stack.empty()) {
        const int32_t i = stack.back();
        stack.pop_back();
        const int r = i / cols, c = i % cols;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            if (!dr && !dc) continue;
            const int rr = r + dr, cc = c + dc;
            if (!free_at(rr, cc)) continue;
            if (dr && dc && (!free_at(r + dr, c) || !free_at(r, c + dc))) continue;  // corner
            const size_t j = static_cast<size_t>(rr) * cols + cc;
            if ((*labels)[j] >= 0) continue;
            (*labels)[j] = n;
            stack.push_back(static_cast<int32_t>(j));
          }
      }
      ++n;
    }
  return n;
}

std::vector<float> clearance_cells(const std::vector<uint8_t>& obstacle, int rows, int cols) {
  cv::Mat freem(rows, cols, CV_8U);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c)
      freem.at<uint8_t>(r, c) = obstacle[static_cast<size_t>(r) * cols + c] ? 0 : 255;
  cv::Mat dist;
  cv::distanceTransform(freem, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  std::vector<float> out(static_cast<size_t>(rows) * cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out[static_cast<size_t>(r) * cols + c] = dist.at<float>(r, c);
  return out;
}

void ClearanceTransform::reserve(int rows, int cols) {
  rows_ = std::max(rows, 1);
  cols_ = std::max(cols, 1);
  col_.assign(static_cast<size_t>(rows_) * cols_, 0.0);
  z_.assign(static_cast<size_t>(std::max(rows_, cols_)) + 1, 0.0);
  line_.assign(static_cast<size_t>(std::max(rows_, cols_)), 0.0);
  v_.assign(static_cast<size_t>(std::max(rows_, cols_)), 0);
}

// d[q * stride] <- min over p with finite d[p * stride] of (q - p)^2 + d[p * stride] (infinity
// when none): the lower envelope of the parabolas rooted at the finite samples.
void ClearanceTransform::envelope_1d(double* d, int n, int stride) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double* f = line_.data();
  for (int q = 0; q < n; ++q) line_[q] = d[static_cast<size_t>(q) * stride];
  int k = -1;
  for (int q = 0; q < n; ++q) {
    if (!(f[q] < kInf)) continue;
    double s = -kInf;
    while (k >= 0) {
      const int p = v_[k];
      s = ((f[q] + double(q) * q) - (f[p] + double(p) * p)) / (2.0 * (q - p));
      if (s > z_[k]) break;
      --k;
    }
    if (k < 0) s = -kInf;
    ++k;
    v_[k] = q;
    z_[k] = s;
  }
  if (k < 0) return;  // no finite sample: the line stays infinite
  int j = 0;
  for (int q = 0; q < n; ++q) {
    while (j < k && z_[j + 1] < q) ++j;
    const int p = v_[j];
    d[static_cast<size_t>(q) * stride] = double(q - p) * (q - p) + f[p];
  }
}

bool ClearanceTransform::compute(const uint8_t* obstacle, int rows, int cols, float* out) {
  if (rows < 1 || cols < 1 || rows > rows_ || cols > cols_ ||
      static_cast<size_t>(rows) * cols > col_.size())
    return false;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr float kNone = 31622776.0f;  // cv::distanceTransform's distance when nothing is near
  double* g = col_.data();
  // Squared-distance seeds (0 at obstacles, infinity elsewhere), then the column and row passes.
  for (size_t i = 0; i < static_cast<size_t>(rows) * cols; ++i) g[i] = obstacle[i] ? 0.0 : kInf;
  for (int c = 0; c < cols; ++c) envelope_1d(g + c, rows, cols);
  for (int r = 0; r < rows; ++r) {
    double* row = g + static_cast<size_t>(r) * cols;
    envelope_1d(row, cols, 1);
    float* o = out + static_cast<size_t>(r) * cols;
    for (int c = 0; c < cols; ++c)
      o[c] = row[c] < kInf ? static_cast<float>(std::sqrt(row[c])) : kNone;
  }
  return true;
}

}  // namespace polibot::maps
