// Native dense RGB-D alignment kernels: the fast twins of mapper/slam/_align.py's numpy reference
// (`smooth_depth_reference`, `build_level_reference`, `normal_equations_reference`). Same math, same float64,
// the same operation order per pixel, so results agree to float64 round-off (tests/mapper/test_slam_align_native.py).
//
// normal_equations: one Gauss-Newton iteration's inner loop at one pyramid level. For each valid source pixel:
// transform by ref_from_source, project into the reference, associate with the nearest reference pixel
// (projective), point-to-plane residual + Jacobian (left perturbation, xi = (omega, upsilon)), Huber weight; and
// the photometric residual (bilinear reference intensity minus source intensity) + Jacobian. Accumulates
// A = sum w J J^T and g = sum w J r over both terms, plus the finest-level score (geometric inliers within
// inlier_threshold_m and their squared residual sum).
//
// Determinism: the source points are cut into fixed blocks of kBlock points (independent of the thread count);
// each block accumulates into its own slot and the slots are summed in block order afterwards, so the result
// is bit-identical for any number of OpenMP threads.
//
// Plain C++ (no AVX2 / SSE2 copies): the loop is gathers from the reference images at data-dependent pixels,
// and at 160x120 one iteration is ~0.1-0.3 ms (bench/bench_align.py), far below the Python around it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

using darray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using barray = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

constexpr int64_t kBlock = 256;  // source points per accumulation block

int resolve_threads(int n) { return n > 0 ? n : omp_get_max_threads(); }

void check_2d(const py::array& a, const char* name) {
  if (a.ndim() != 2) throw std::invalid_argument(std::string(name) + " must be 2-D (H, W)");
}

void check_shape(const py::array& a, std::initializer_list<py::ssize_t> shape, const char* name) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  int k = 0;
  for (py::ssize_t s : shape) {
    if (!ok) break;
    if (s >= 0 && a.shape(k) != s) ok = false;
    ++k;
  }
  if (!ok) throw std::invalid_argument(std::string(name) + " has the wrong shape");
}

// --- smoothing --------------------------------------------------------------------------------------------

// Truncated bilateral filter, exactly smooth_depth_reference: a Gaussian-weighted mean over the (2r+1)^2 window
// of the valid neighbours within max_step_rel of the centre's depth; zero-padded borders; invalid stays 0.
darray smooth_depth(const darray& depth, int radius, double sigma, double max_step_rel, int num_threads) {
  check_2d(depth, "depth_m");
  if (radius < 0) throw std::invalid_argument("radius_px must be >= 0");
  const int64_t h = depth.shape(0), w = depth.shape(1);
  darray out({h, w});
  const double* d = depth.data();
  double* o = out.mutable_data();
  const int side = 2 * radius + 1;
  std::vector<double> spatial(static_cast<size_t>(side) * side);
  for (int dv = -radius; dv <= radius; ++dv)
    for (int du = -radius; du <= radius; ++du)
      spatial[(dv + radius) * side + du + radius] = std::exp(-(du * du + dv * dv) / (2 * sigma * sigma));
  {
    py::gil_scoped_release nogil;
#pragma omp parallel for schedule(static) num_threads(resolve_threads(num_threads))
    for (int64_t v = 0; v < h; ++v) {
      for (int64_t u = 0; u < w; ++u) {
        const double c = d[v * w + u];
        double acc = 0.0, wsum = 0.0;
        // The reference adds every window offset (zero-weight ones too) in (dv, du) order; so does this.
        for (int dv = -radius; dv <= radius; ++dv) {
          for (int du = -radius; du <= radius; ++du) {
            const int64_t vv = v + dv, uu = u + du;
            const double n = (vv >= 0 && vv < h && uu >= 0 && uu < w) ? d[vv * w + uu] : 0.0;
            const double wt = spatial[(dv + radius) * side + du + radius] *
                              ((n > 0 && std::fabs(n - c) < max_step_rel * c) ? 1.0 : 0.0);
            acc += wt * n;
            wsum += wt;
          }
        }
        o[v * w + u] = c > 0 ? acc / std::max(wsum, 1e-12) : 0.0;
      }
    }
  }
  return out;
}

// --- one pyramid level ------------------------------------------------------------------------------------

// Vertices, central-difference normals (invalid at holes, borders and jumps over 10 % of the depth), the
// intensity and its np.gradient derivatives, and the valid vertices / intensities in row-major order.
py::tuple build_level(const darray& depth, const darray& gray, double fx, double fy, double cx, double cy) {
  check_2d(depth, "depth_m");
  const int64_t h = depth.shape(0), w = depth.shape(1);
  check_shape(gray, {h, w}, "gray");
  if (h < 2 || w < 2) throw std::invalid_argument("a pyramid level needs at least 2x2 pixels");
  darray verts({h, w, py::ssize_t{3}}), normals({h, w, py::ssize_t{3}}), gg({h * w, py::ssize_t{3}});
  barray ok({h, w});
  const double* d = depth.data();
  const double* g = gray.data();
  double* V = verts.mutable_data();
  double* N = normals.mutable_data();
  double* G = gg.mutable_data();
  uint8_t* K = ok.mutable_data();
  int64_t m = 0;
  for (int64_t i = 0; i < h * w; ++i) m += d[i] > 0;
  darray points({m, py::ssize_t{3}}), point_gray({m});
  double* P = points.mutable_data();
  double* PG = point_gray.mutable_data();
  {
    py::gil_scoped_release nogil;
    for (int64_t v = 0; v < h; ++v)
      for (int64_t u = 0; u < w; ++u) {
        const double z = d[v * w + u];
        double* p = V + 3 * (v * w + u);
        p[0] = (static_cast<double>(u) - cx) / fx * z;
        p[1] = (static_cast<double>(v) - cy) / fy * z;
        p[2] = z;
      }
    std::fill(N, N + 3 * h * w, 0.0);
    std::fill(K, K + h * w, uint8_t{0});
    if (h >= 3 && w >= 3) {
      for (int64_t v = 1; v < h - 1; ++v)
        for (int64_t u = 1; u < w - 1; ++u) {
          const int64_t i = v * w + u;
          const double* r = V + 3 * (i + 1);
          const double* l = V + 3 * (i - 1);
          const double* dn = V + 3 * (i + w);
          const double* up = V + 3 * (i - w);
          const double a0 = r[0] - l[0], a1 = r[1] - l[1], a2 = r[2] - l[2];
          const double b0 = dn[0] - up[0], b1 = dn[1] - up[1], b2 = dn[2] - up[2];
          double n0 = a1 * b2 - a2 * b1, n1 = a2 * b0 - a0 * b2, n2 = a0 * b1 - a1 * b0;
          const double len = std::sqrt(n0 * n0 + n1 * n1 + n2 * n2);
          const double c = d[i];
          bool good = c > 0 && d[i + 1] > 0 && d[i - 1] > 0 && d[i + w] > 0 && d[i - w] > 0;
          const double jump = std::max(std::fabs(d[i + 1] - d[i - 1]), std::fabs(d[i + w] - d[i - w]));
          good = good && jump < 0.1 * c && len > 0;
          const double inv = std::max(len, 1e-12);
          n0 /= inv;
          n1 /= inv;
          n2 /= inv;
          const double* p = V + 3 * i;
          if (n0 * p[0] + n1 * p[1] + n2 * p[2] > 0) {
            n0 = -n0;
            n1 = -n1;
            n2 = -n2;
          }
          N[3 * i] = n0;
          N[3 * i + 1] = n1;
          N[3 * i + 2] = n2;
          K[i] = good;
        }
    }
    // np.gradient: central differences inside, one-sided at the borders (edge_order=1).
    for (int64_t v = 0; v < h; ++v)
      for (int64_t u = 0; u < w; ++u) {
        const int64_t i = v * w + u;
        double gu, gv;
        if (u == 0) gu = g[i + 1] - g[i];
        else if (u == w - 1) gu = g[i] - g[i - 1];
        else gu = (g[i + 1] - g[i - 1]) / 2.0;
        if (v == 0) gv = g[i + w] - g[i];
        else if (v == h - 1) gv = g[i] - g[i - w];
        else gv = (g[i + w] - g[i - w]) / 2.0;
        G[3 * i] = g[i];
        G[3 * i + 1] = gu;
        G[3 * i + 2] = gv;
      }
    int64_t k = 0;
    for (int64_t i = 0; i < h * w; ++i)
      if (d[i] > 0) {
        P[3 * k] = V[3 * i];
        P[3 * k + 1] = V[3 * i + 1];
        P[3 * k + 2] = V[3 * i + 2];
        PG[k] = g[i];
        ++k;
      }
  }
  return py::make_tuple(verts, normals, ok, gg, points, point_gray);
}

// --- normal equations -------------------------------------------------------------------------------------

struct Accum {
  double a[21] = {0};  // upper triangle of A, row-major
  double g[6] = {0};
  int64_t n_geo = 0, n_col = 0, n_inliers = 0;
  double inlier_sq = 0.0;

  // Fully unrolled (the triangle's index arithmetic otherwise costs as much as the products).
  template <int P>
  inline void add_row(const double* j, double jw) {
    constexpr int base = P * 6 - P * (P - 1) / 2;
#pragma GCC unroll 6
    for (int q = P; q < 6; ++q) a[base + q - P] += jw * j[q];
  }
  inline void add(const double* j, double wt, double r) {
    const double jw[6] = {j[0] * wt, j[1] * wt, j[2] * wt, j[3] * wt, j[4] * wt, j[5] * wt};
    add_row<0>(j, jw[0]);
    add_row<1>(j, jw[1]);
    add_row<2>(j, jw[2]);
    add_row<3>(j, jw[3]);
    add_row<4>(j, jw[4]);
    add_row<5>(j, jw[5]);
#pragma GCC unroll 6
    for (int p = 0; p < 6; ++p) g[p] += jw[p] * r;
  }
  void merge(const Accum& o) {
    for (int k = 0; k < 21; ++k) a[k] += o.a[k];
    for (int k = 0; k < 6; ++k) g[k] += o.g[k];
    n_geo += o.n_geo;
    n_col += o.n_col;
    n_inliers += o.n_inliers;
    inlier_sq += o.inlier_sq;
  }
};

inline double round_half_even(double x) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
  volatile double y = x + kMagic;                 // volatile: the sum must be rounded to double here
  return y - kMagic;
}

inline double huber(double r, double delta) {
  const double a = std::fabs(r);
  return a <= delta ? 1.0 : delta / std::max(a, 1e-12);
}

py::tuple normal_equations(const darray& points, const darray& point_gray, const darray& ref_vertices,
                           const darray& ref_normals, const barray& ref_normal_ok, const darray& ref_depth,
                           const darray& ref_gray_grads, const darray& ref_from_source, double fx, double fy,
                           double cx, double cy, double max_pair_distance_m, double huber_depth_m,
                           double huber_color, double color_weight, double inlier_threshold_m,
                           bool want_residuals, int num_threads) {
  check_shape(points, {-1, 3}, "points");
  const int64_t m = points.shape(0);
  check_shape(point_gray, {m}, "point_gray");
  check_2d(ref_depth, "ref depth");
  const int64_t h = ref_depth.shape(0), w = ref_depth.shape(1);
  check_shape(ref_vertices, {h, w, 3}, "ref vertices");
  check_shape(ref_normals, {h, w, 3}, "ref normals");
  check_shape(ref_normal_ok, {h, w}, "ref normal_ok");
  check_shape(ref_gray_grads, {h * w, 3}, "ref gray_grads");
  check_shape(ref_from_source, {4, 4}, "ref_from_source");
  const double* T = ref_from_source.data();
  const double R[9] = {T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]};
  const double t[3] = {T[3], T[7], T[11]};
  const double* P = points.data();
  const double* PG = point_gray.data();
  const double* RV = ref_vertices.data();
  const double* RN = ref_normals.data();
  const uint8_t* RK = ref_normal_ok.data();
  const double* RD = ref_depth.data();
  const double* RG = ref_gray_grads.data();
  const double max_d2 = max_pair_distance_m * max_pair_distance_m;
  const bool colour = color_weight > 0 && w >= 2 && h >= 2;
  const int64_t blocks = (m + kBlock - 1) / kBlock;
  std::vector<Accum> acc(static_cast<size_t>(blocks));
  // Per-point residual slots (NaN = no residual), compacted in point order afterwards.
  std::vector<double> r_geo_all, r_col_all;
  if (want_residuals) {
    r_geo_all.assign(static_cast<size_t>(m), NAN);
    r_col_all.assign(static_cast<size_t>(m), NAN);
  }
  {
    py::gil_scoped_release nogil;
#pragma omp parallel for schedule(static) num_threads(resolve_threads(num_threads))
    for (int64_t b = 0; b < blocks; ++b) {
      Accum A;  // local, so the compiler keeps it out of the output's way; stored once per block
      const int64_t end = std::min(m, (b + 1) * kBlock);
      for (int64_t i = b * kBlock; i < end; ++i) {
        const double* p = P + 3 * i;
        const double y0 = p[0] * R[0] + p[1] * R[1] + p[2] * R[2] + t[0];
        const double y1 = p[0] * R[3] + p[1] * R[4] + p[2] * R[5] + t[1];
        const double y2 = p[0] * R[6] + p[1] * R[7] + p[2] * R[8] + t[2];
        if (!(y2 > 1e-3)) continue;
        const double iz = 1.0 / y2;
        const double u = fx * y0 * iz + cx;
        const double v = fy * y1 * iz + cy;
        // geometric term: nearest reference pixel, rounded half to even as np.rint does (the 1.5 * 2^52 trick:
        // exact for |x| < 2^51, and the range test comes first; a libm call per pixel cost more than the rest)
        const bool near_image = u > -1.0 && u < static_cast<double>(w) + 1.0 && v > -1.0 &&
                                v < static_cast<double>(h) + 1.0;
        const double uf = near_image ? round_half_even(u) : -1.0, vf = near_image ? round_half_even(v) : -1.0;
        if (uf >= 0 && uf < static_cast<double>(w) && vf >= 0 && vf < static_cast<double>(h)) {
          const int64_t q = static_cast<int64_t>(vf) * w + static_cast<int64_t>(uf);
          if (RK[q]) {
            const double* vq = RV + 3 * q;
            const double* nq = RN + 3 * q;
            const double e0 = y0 - vq[0], e1 = y1 - vq[1], e2 = y2 - vq[2];
            if (e0 * e0 + e1 * e1 + e2 * e2 < max_d2) {
              const double r = e0 * nq[0] + e1 * nq[1] + e2 * nq[2];
              const double j[6] = {y1 * nq[2] - y2 * nq[1], y2 * nq[0] - y0 * nq[2], y0 * nq[1] - y1 * nq[0],
                                   nq[0], nq[1], nq[2]};
              A.add(j, huber(r, huber_depth_m), r);
              ++A.n_geo;
              if (std::fabs(r) <= inlier_threshold_m) {
                ++A.n_inliers;
                A.inlier_sq += r * r;
              }
              if (want_residuals) r_geo_all[static_cast<size_t>(i)] = r;
            }
          }
        }
        if (!colour) continue;
        if (!(u >= 0 && u <= static_cast<double>(w - 1) && v >= 0 && v <= static_cast<double>(h - 1))) continue;
        const int64_t u0 = std::min(static_cast<int64_t>(u), w - 2);
        const int64_t v0 = std::min(static_cast<int64_t>(v), h - 2);
        const int64_t f = v0 * w + u0;
        if (!(RD[f] > 0 && RD[f + 1] > 0 && RD[f + w] > 0 && RD[f + w + 1] > 0)) continue;
        const double a = u - static_cast<double>(u0), bb = v - static_cast<double>(v0);
        double s[3];  // intensity, d/du, d/dv interpolated together, in the reference's operation order
        for (int c = 0; c < 3; ++c)
          s[c] = RG[3 * f + c] * (1 - a) * (1 - bb) + RG[3 * (f + 1) + c] * a * (1 - bb) +
                 RG[3 * (f + w) + c] * (1 - a) * bb + RG[3 * (f + w + 1) + c] * a * bb;
        const double r = s[0] - PG[i];
        const double gu = s[1], gv = s[2];
        const double dy0 = gu * fx * iz, dy1 = gv * fy * iz, dy2 = -(gu * fx * y0 + gv * fy * y1) * iz * iz;
        const double j[6] = {y1 * dy2 - y2 * dy1, y2 * dy0 - y0 * dy2, y0 * dy1 - y1 * dy0, dy0, dy1, dy2};
        A.add(j, huber(r, huber_color) * color_weight, r);
        ++A.n_col;
        if (want_residuals) r_col_all[static_cast<size_t>(i)] = r;
      }
      acc[static_cast<size_t>(b)] = A;
    }
  }
  Accum total;
  for (const Accum& a : acc) total.merge(a);  // fixed block order: the same sums for any thread count
  darray a_out({6, 6}), g_out({6});
  double* ao = a_out.mutable_data();
  int k = 0;
  for (int p = 0; p < 6; ++p)
    for (int q = p; q < 6; ++q) {
      ao[p * 6 + q] = total.a[k];
      ao[q * 6 + p] = total.a[k];
      ++k;
    }
  for (int p = 0; p < 6; ++p) g_out.mutable_data()[p] = total.g[p];
  py::object r_geo = py::none(), r_col = py::none();
  if (want_residuals) {
    darray rg({total.n_geo}), rc({total.n_col});
    int64_t kg = 0, kc = 0;
    for (int64_t i = 0; i < m; ++i) {
      if (!std::isnan(r_geo_all[static_cast<size_t>(i)])) rg.mutable_data()[kg++] = r_geo_all[static_cast<size_t>(i)];
      if (!std::isnan(r_col_all[static_cast<size_t>(i)])) rc.mutable_data()[kc++] = r_col_all[static_cast<size_t>(i)];
    }
    r_geo = rg;
    r_col = rc;
  }
  return py::make_tuple(a_out, g_out, total.n_geo, total.n_col, total.n_inliers, total.inlier_sq, r_geo, r_col);
}

}  // namespace

PYBIND11_MODULE(_align_native_ext, mod) {
  mod.doc() = "Native dense RGB-D alignment kernels (OpenMP); see mapper/slam/_align.py";
  mod.def("smooth_depth", &smooth_depth, py::arg("depth_m"), py::arg("radius_px"), py::arg("sigma_px"),
          py::arg("max_step_rel"), py::arg("num_threads") = 0, "Truncated bilateral filter of a depth image.");
  mod.def("build_level", &build_level, py::arg("depth_m"), py::arg("gray"), py::arg("fx"), py::arg("fy"),
          py::arg("cx"), py::arg("cy"),
          "(vertices (h, w, 3), normals (h, w, 3), normal_ok (h, w) uint8, gray_grads (h*w, 3), points (M, 3), "
          "point_gray (M,)) of one pyramid level.");
  mod.def("normal_equations", &normal_equations, py::arg("points"), py::arg("point_gray"), py::arg("ref_vertices"),
          py::arg("ref_normals"), py::arg("ref_normal_ok"), py::arg("ref_depth"), py::arg("ref_gray_grads"),
          py::arg("ref_from_source"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
          py::arg("max_pair_distance_m"), py::arg("huber_depth_m"), py::arg("huber_color"), py::arg("color_weight"),
          py::arg("inlier_threshold_m"), py::arg("want_residuals") = false, py::arg("num_threads") = 0,
          "(A (6, 6), g (6,), n_geo, n_col, n_inliers, inlier_sq_sum, r_geo | None, r_col | None) of one level.");
  mod.def("max_threads", []() { return omp_get_max_threads(); });
}
