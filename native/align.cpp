// Native dense RGB-D alignment kernels: the fast twins of mapper/slam/_align.py's numpy reference
// (`smooth_depth_reference`, `build_level_reference`, `normal_equations_reference`,
// `brightness_affine_reference`). Same math, same float64,
// the same operation order per pixel, so results agree to float64 round-off (tests/mapper/test_slam_align_native.py).
//
// normal_equations: one Gauss-Newton iteration's inner loop at one pyramid level. For each valid source pixel:
// transform by ref_from_source, project into the reference, associate with the nearest reference pixel
// (projective), point-to-plane residual + Jacobian (left perturbation, xi = (omega, upsilon)), Huber weight; and
// the photometric residual (bilinear reference intensity minus source intensity) + Jacobian. Accumulates
// A = sum w J J^T and g = sum w J r over both terms, plus the finest-level score (geometric inliers within
// inlier_threshold_m and their squared residual sum).
//
// Summation order: the source points are cut into fixed blocks of kBlock points; each block accumulates into its
// own slot and the slots are summed in block order afterwards. The kernels run on the caller's one thread (on a
// shared 2-core machine an OpenMP team lost to its barrier; see _align.py), the block order is what fixes the
// round-off.
//
// The per-pixel part is plain C++ (gathers from the reference images at data-dependent pixels); the sums of
// A and g run over each block's rows as vector dot products, in an AVX2 and a baseline (SSE2) clone picked at load
// time (`accumulate_rows`), so the build stays portable. gauss_newton runs a level's whole loop (solve, pose update,
// stopping test) in one call: the numpy around each iteration had cost ~40 % of the kernel.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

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
darray smooth_depth(const darray& depth, int radius, double sigma, double max_step_rel) {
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

  void merge(const Accum& o) {
    for (int k = 0; k < 21; ++k) a[k] += o.a[k];
    for (int k = 0; k < 6; ++k) g[k] += o.g[k];
    n_geo += o.n_geo;
    n_col += o.n_col;
    n_inliers += o.n_inliers;
    inlier_sq += o.inlier_sq;
  }
};

constexpr int kRowCap = 64;  // rows per flush: 13 x 64 doubles stay in L1

// A += sum jw j^T, g += sum jw r over a block's rows. Runtime dispatch on x86-64: an AVX2 clone and the baseline
// (SSE2) one, chosen by the loader (GCC ifunc); elsewhere the plain loop. The vector lanes reassociate each sum
// (a fixed order for a given clone), a round-off-level difference from numpy.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
void accumulate_rows(const double (*jw)[kRowCap], const double (*j)[kRowCap], const double* r, int n, double* a,
                     double* g) {
  int k = 0;
  for (int p = 0; p < 6; ++p) {
    const double* x = jw[p];
    for (int q = p; q < 6; ++q) {
      const double* y = j[q];
      double s = 0.0;
#pragma omp simd reduction(+ : s) aligned(x, y : 32)
      for (int i = 0; i < n; ++i) s += x[i] * y[i];
      a[k++] += s;
    }
    double s = 0.0;
#pragma omp simd reduction(+ : s) aligned(x : 32)
    for (int i = 0; i < n; ++i) s += x[i] * r[i];
    g[p] += s;
  }
}

// One block's residual rows, stored column-wise (SoA) so that the 27 sums of A and g run as vector dot products:
// accumulated one row at a time, the 27 accumulators do not fit in registers and every product became a load, an
// add and a store (half of the kernel's time, bench/bench_align.py). Rows in point order, flushed every kRowCap.
struct Rows {
  static constexpr int kCap = kRowCap;
  alignas(32) double j[6][kCap];
  alignas(32) double jw[6][kCap];           // j * weight
  alignas(32) double r[kCap];
  int n = 0;
  inline void push(const double* jr, double wt, double res) {
    for (int p = 0; p < 6; ++p) {
      j[p][n] = jr[p];
      jw[p][n] = jr[p] * wt;
    }
    r[n] = res;
    ++n;
  }
  inline void flush(double* a, double* g) {
    accumulate_rows(jw, j, r, n, a, g);
    n = 0;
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

// The inputs of one level's normal equations, as raw pointers (the GIL is released while they are read).
struct LevelPair {
  const double* P;   // (m, 3) source points
  const double* PG;  // (m,) source intensities
  int64_t m;
  const double *RV, *RN, *RD, *RG;  // reference vertices (h, w, 3), normals, depth (h, w), gray_grads (h*w, 3)
  const uint8_t* RK;                // reference normal_ok (h, w)
  int64_t h, w;
  double fx, fy, cx, cy;
};

struct Robust {
  double max_pair_distance_m, huber_depth_m, huber_color, color_weight, inlier_threshold_m;
};

LevelPair level_pair(const darray& points, const darray& point_gray, const darray& ref_vertices,
                     const darray& ref_normals, const barray& ref_normal_ok, const darray& ref_depth,
                     const darray& ref_gray_grads, double fx, double fy, double cx, double cy) {
  check_shape(points, {-1, 3}, "points");
  const int64_t m = points.shape(0);
  check_shape(point_gray, {m}, "point_gray");
  check_2d(ref_depth, "ref depth");
  const int64_t h = ref_depth.shape(0), w = ref_depth.shape(1);
  check_shape(ref_vertices, {h, w, 3}, "ref vertices");
  check_shape(ref_normals, {h, w, 3}, "ref normals");
  check_shape(ref_normal_ok, {h, w}, "ref normal_ok");
  check_shape(ref_gray_grads, {h * w, 3}, "ref gray_grads");
  return LevelPair{points.data(),     point_gray.data(), m, ref_vertices.data(), ref_normals.data(),
                   ref_depth.data(),  ref_gray_grads.data(), ref_normal_ok.data(), h, w, fx, fy, cx, cy};
}

// The sums at pose (R row-major (3, 3), t (3,)); r_geo_all / r_col_all (m,) per-point residual slots (NaN = none)
// when non-null. Call without the GIL.
Accum normal_equations_core(const LevelPair& L, const double* R, const double* t, const Robust& rb,
                            double* r_geo_all, double* r_col_all) {
  const double* P = L.P;
  const double* PG = L.PG;
  const double *RV = L.RV, *RN = L.RN, *RD = L.RD, *RG = L.RG;
  const uint8_t* RK = L.RK;
  const int64_t m = L.m, h = L.h, w = L.w;
  const double fx = L.fx, fy = L.fy, cx = L.cx, cy = L.cy;
  const double max_d2 = rb.max_pair_distance_m * rb.max_pair_distance_m;
  const double huber_depth_m = rb.huber_depth_m, huber_color = rb.huber_color, color_weight = rb.color_weight;
  const double inlier_threshold_m = rb.inlier_threshold_m;
  const bool want_residuals = r_geo_all != nullptr;
  const bool colour = color_weight > 0 && w >= 2 && h >= 2;
  const int64_t blocks = (m + kBlock - 1) / kBlock;
  std::vector<Accum> acc(static_cast<size_t>(blocks));
  for (int64_t b = 0; b < blocks; ++b) {
    Accum A;  // local, so the compiler keeps it out of the output's way; stored once per block
    Rows rows;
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
            rows.push(j, huber(r, huber_depth_m), r);
            if (rows.n == Rows::kCap) rows.flush(A.a, A.g);
            ++A.n_geo;
            if (std::fabs(r) <= inlier_threshold_m) {
              ++A.n_inliers;
              A.inlier_sq += r * r;
            }
            if (want_residuals) r_geo_all[i] = r;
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
      rows.push(j, huber(r, huber_color) * color_weight, r);
      if (rows.n == Rows::kCap) rows.flush(A.a, A.g);
      ++A.n_col;
      if (want_residuals) r_col_all[i] = r;
    }
    rows.flush(A.a, A.g);
    acc[static_cast<size_t>(b)] = A;
  }
  Accum total;
  for (const Accum& a : acc) total.merge(a);  // fixed block order
  return total;
}

void full_matrix(const Accum& total, double* a6x6) {
  int k = 0;
  for (int p = 0; p < 6; ++p)
    for (int q = p; q < 6; ++q) {
      a6x6[p * 6 + q] = total.a[k];
      a6x6[q * 6 + p] = total.a[k];
      ++k;
    }
}

py::tuple normal_equations(const darray& points, const darray& point_gray, const darray& ref_vertices,
                           const darray& ref_normals, const barray& ref_normal_ok, const darray& ref_depth,
                           const darray& ref_gray_grads, const darray& ref_from_source, double fx, double fy,
                           double cx, double cy, double max_pair_distance_m, double huber_depth_m,
                           double huber_color, double color_weight, double inlier_threshold_m,
                           bool want_residuals) {
  const LevelPair L = level_pair(points, point_gray, ref_vertices, ref_normals, ref_normal_ok, ref_depth,
                                 ref_gray_grads, fx, fy, cx, cy);
  check_shape(ref_from_source, {4, 4}, "ref_from_source");
  const double* T = ref_from_source.data();
  const double R[9] = {T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]};
  const double t[3] = {T[3], T[7], T[11]};
  const Robust rb{max_pair_distance_m, huber_depth_m, huber_color, color_weight, inlier_threshold_m};
  const int64_t m = L.m;
  // Per-point residual slots (NaN = no residual), compacted in point order afterwards.
  std::vector<double> r_geo_all, r_col_all;
  if (want_residuals) {
    r_geo_all.assign(static_cast<size_t>(m), NAN);
    r_col_all.assign(static_cast<size_t>(m), NAN);
  }
  Accum total;
  {
    py::gil_scoped_release nogil;
    total = normal_equations_core(L, R, t, rb, want_residuals ? r_geo_all.data() : nullptr,
                                  want_residuals ? r_col_all.data() : nullptr);
  }
  darray a_out({6, 6}), g_out({6});
  full_matrix(total, a_out.mutable_data());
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

// --- Gauss-Newton at one level ------------------------------------------------------------------------------
// The loop of _align.py's `_gauss_newton_reference`, so that a level costs one call from Python instead of one per
// iteration (the numpy bookkeeping around each kernel call, eigvalsh, solve, an SVD, cost ~40 % of the kernel).

// Eigenvalues of a symmetric 6x6 matrix (cyclic Jacobi), ascending: only the well-posedness test uses them.
void eigenvalues_sym6(const double* a_in, double* eig) {
  double a[36];
  std::copy(a_in, a_in + 36, a);
  for (int sweep = 0; sweep < 60; ++sweep) {
    double off = 0.0, diag = 0.0;
    for (int p = 0; p < 6; ++p) {
      diag += a[p * 6 + p] * a[p * 6 + p];
      for (int q = p + 1; q < 6; ++q) off += a[p * 6 + q] * a[p * 6 + q];
    }
    if (off <= 1e-32 * diag || off == 0.0) break;
    for (int p = 0; p < 5; ++p)
      for (int q = p + 1; q < 6; ++q) {
        const double apq = a[p * 6 + q];
        if (apq == 0.0) continue;
        const double theta = (a[q * 6 + q] - a[p * 6 + p]) / (2.0 * apq);
        const double tt = (theta >= 0 ? 1.0 : -1.0) / (std::fabs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(tt * tt + 1.0), sn = tt * c;
        for (int k = 0; k < 6; ++k) {  // A <- J^T A J, rows and columns p, q
          const double akp = a[k * 6 + p], akq = a[k * 6 + q];
          a[k * 6 + p] = c * akp - sn * akq;
          a[k * 6 + q] = sn * akp + c * akq;
        }
        for (int k = 0; k < 6; ++k) {
          const double apk = a[p * 6 + k], aqk = a[q * 6 + k];
          a[p * 6 + k] = c * apk - sn * aqk;
          a[q * 6 + k] = sn * apk + c * aqk;
        }
      }
  }
  for (int p = 0; p < 6; ++p) eig[p] = a[p * 6 + p];
  std::sort(eig, eig + 6);
}

// x = A^-1 b, Gaussian elimination with partial pivoting (LAPACK's gesv, as np.linalg.solve).
void solve6(const double* a_in, const double* b_in, double* x) {
  double a[36], b[6];
  std::copy(a_in, a_in + 36, a);
  std::copy(b_in, b_in + 6, b);
  for (int c = 0; c < 6; ++c) {
    int piv = c;
    for (int r = c + 1; r < 6; ++r)
      if (std::fabs(a[r * 6 + c]) > std::fabs(a[piv * 6 + c])) piv = r;
    if (piv != c) {
      for (int k = 0; k < 6; ++k) std::swap(a[c * 6 + k], a[piv * 6 + k]);
      std::swap(b[c], b[piv]);
    }
    for (int r = c + 1; r < 6; ++r) {
      const double f = a[r * 6 + c] / a[c * 6 + c];
      for (int k = c; k < 6; ++k) a[r * 6 + k] -= f * a[c * 6 + k];
      b[r] -= f * b[c];
    }
  }
  for (int r = 5; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < 6; ++k) s -= a[r * 6 + k] * x[k];
    x[r] = s / a[r * 6 + r];
  }
}

// Rodrigues, as _align.py's rotation_from_vector.
void rotation_from_vector(const double* w, double* R) {
  const double th = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  const double k[9] = {0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0};
  double kk[9];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) kk[i * 3 + j] = k[i * 3] * k[j] + k[i * 3 + 1] * k[3 + j] + k[i * 3 + 2] * k[6 + j];
  const double a = th < 1e-12 ? 1.0 : std::sin(th) / th;
  const double b = th < 1e-12 ? 0.0 : (1.0 - std::cos(th)) / (th * th);
  for (int i = 0; i < 9; ++i) R[i] = (i % 4 == 0 ? 1.0 : 0.0) + a * k[i] + b * kk[i];
}

// Up to `iterations` steps from ref_from_source: solve, left-multiply exp(xi), stop when |xi| < step_tolerance or
// when the system is ill-posed (smallest eigenvalue <= 1e-9 of the largest). The rotation is re-orthonormalised by
// the caller once per level (each step's Rodrigues rotation is orthonormal to round-off).
// Returns (ref_from_source (4, 4), steps, well_posed).
py::tuple gauss_newton(const darray& points, const darray& point_gray, const darray& ref_vertices,
                       const darray& ref_normals, const barray& ref_normal_ok, const darray& ref_depth,
                       const darray& ref_gray_grads, const darray& ref_from_source, double fx, double fy, double cx,
                       double cy, double max_pair_distance_m, double huber_depth_m, double huber_color,
                       double color_weight, double inlier_threshold_m, int iterations, double step_tolerance) {
  const LevelPair L = level_pair(points, point_gray, ref_vertices, ref_normals, ref_normal_ok, ref_depth,
                                 ref_gray_grads, fx, fy, cx, cy);
  check_shape(ref_from_source, {4, 4}, "ref_from_source");
  const Robust rb{max_pair_distance_m, huber_depth_m, huber_color, color_weight, inlier_threshold_m};
  darray pose_out({4, 4});
  double* T = pose_out.mutable_data();
  std::copy(ref_from_source.data(), ref_from_source.data() + 16, T);
  int steps = 0;
  bool well_posed = true;
  {
    py::gil_scoped_release nogil;
    for (int it = 0; it < iterations; ++it) {
      const double R[9] = {T[0], T[1], T[2], T[4], T[5], T[6], T[8], T[9], T[10]};
      const double t[3] = {T[3], T[7], T[11]};
      const Accum s = normal_equations_core(L, R, t, rb, nullptr, nullptr);
      double a[36], eig[6], xi[6];
      full_matrix(s, a);
      eigenvalues_sym6(a, eig);
      if (eig[0] <= 1e-9 * std::max(eig[5], 1e-30)) {
        well_posed = false;
        break;
      }
      double neg_g[6];
      for (int p = 0; p < 6; ++p) neg_g[p] = -s.g[p];
      solve6(a, neg_g, xi);
      double dR[9];
      rotation_from_vector(xi, dR);
      double out[16];  // step @ T, step = [dR, xi[3:]; 0 0 0 1]
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 4; ++j)
          out[i * 4 + j] = dR[i * 3] * T[j] + dR[i * 3 + 1] * T[4 + j] + dR[i * 3 + 2] * T[8 + j] +
                           (j == 3 ? xi[3 + i] : 0.0);
      }
      std::copy(out, out + 12, T);
      ++steps;
      double n2 = 0.0;
      for (int p = 0; p < 6; ++p) n2 += xi[p] * xi[p];
      if (std::sqrt(n2) < step_tolerance) break;
    }
  }
  return py::make_tuple(pose_out, steps, well_posed);
}

// --- brightness fit -----------------------------------------------------------------------------------------

// brightness_affine_reference's fit, same pairing and the same IRLS: source points transformed into the
// reference, projected to the nearest pixel (round half to even, as np.rint), kept where the reference depth is
// valid and within max_pair_distance_m of the point's own; then `iterations` rounds of weighted least squares of
// reference gray ~ a * source gray + b with the photometric Huber weights. (1, 0) where the reference returns it.
// The sums run in point order (numpy's are pairwise): the two agree to float64 round-off.
py::tuple brightness_affine(const darray& points, const darray& point_gray, const darray& ref_depth,
                            const darray& ref_gray_grads, const darray& ref_from_source, double fx, double fy,
                            double cx, double cy, double max_pair_distance_m, double huber_color, int iterations,
                            int64_t min_pairs, double gain_min, double gain_max) {
  check_shape(points, {-1, 3}, "points");
  const int64_t n = points.shape(0);
  check_shape(point_gray, {n}, "point_gray");
  check_2d(ref_depth, "ref_depth");
  const int64_t h = ref_depth.shape(0), w = ref_depth.shape(1);
  check_shape(ref_gray_grads, {h * w, 3}, "ref_gray_grads");
  check_shape(ref_from_source, {4, 4}, "ref_from_source");
  const double* P = points.data();
  const double* pg = point_gray.data();
  const double* D = ref_depth.data();
  const double* G = ref_gray_grads.data();
  const double* T = ref_from_source.data();
  double a = 1.0, b = 0.0;
  bool fitted = true;
  {
    py::gil_scoped_release nogil;
    std::vector<double> xs, gs;
    xs.reserve(static_cast<size_t>(n));
    gs.reserve(static_cast<size_t>(n));
    for (int64_t i = 0; i < n; ++i) {
      const double px = P[3 * i], py_ = P[3 * i + 1], pz = P[3 * i + 2];
      const double y0 = px * T[0] + py_ * T[1] + pz * T[2] + T[3];
      const double y1 = px * T[4] + py_ * T[5] + pz * T[6] + T[7];
      const double z = px * T[8] + py_ * T[9] + pz * T[10] + T[11];
      if (!(z > 1e-3)) continue;
      const double uf = std::nearbyint(fx * y0 / z + cx), vf = std::nearbyint(fy * y1 / z + cy);
      if (!(uf >= 0.0 && uf < static_cast<double>(w) && vf >= 0.0 && vf < static_cast<double>(h))) continue;
      const int64_t flat = static_cast<int64_t>(vf) * w + static_cast<int64_t>(uf);
      const double rz = D[flat];
      if (!(rz > 0.0) || !(std::abs(rz - z) < max_pair_distance_m)) continue;
      xs.push_back(pg[i]);
      gs.push_back(G[3 * flat]);
    }
    const size_t m = xs.size();
    if (static_cast<int64_t>(m) < min_pairs) {
      fitted = false;
    } else {
      std::vector<double> wt(m, 1.0);
      for (int it = 0; it < iterations && fitted; ++it) {
        double sw = 0.0, sx = 0.0, sg = 0.0, sxx = 0.0, sxg = 0.0;
        for (size_t k = 0; k < m; ++k) {
          const double wk = wt[k], x = xs[k], g = gs[k];
          sw += wk;
          sx += wk * x;
          sg += wk * g;
          sxx += wk * x * x;
          sxg += wk * x * g;
        }
        const double det = sw * sxx - sx * sx;
        if (det <= 1e-12 * std::max(sw * sxx, 1e-30)) {  // one intensity only: gain and offset not separable
          fitted = false;
          break;
        }
        a = (sw * sxg - sx * sg) / det;
        b = (sg - a * sx) / sw;
        for (size_t k = 0; k < m; ++k) {
          const double r = std::abs(gs[k] - (a * xs[k] + b));
          wt[k] = r <= huber_color ? 1.0 : huber_color / std::max(r, 1e-12);
        }
      }
      if (fitted && (!(gain_min <= a && a <= gain_max) || !std::isfinite(b))) fitted = false;
    }
  }
  if (!fitted) return py::make_tuple(1.0, 0.0);
  return py::make_tuple(a, b);
}

}  // namespace

PYBIND11_MODULE(_align_native_ext, mod) {
  mod.doc() = "Native dense RGB-D alignment kernels (one thread, SIMD sums); see mapper/slam/_align.py";
  mod.def("smooth_depth", &smooth_depth, py::arg("depth_m"), py::arg("radius_px"), py::arg("sigma_px"),
          py::arg("max_step_rel"), "Truncated bilateral filter of a depth image.");
  mod.def("build_level", &build_level, py::arg("depth_m"), py::arg("gray"), py::arg("fx"), py::arg("fy"),
          py::arg("cx"), py::arg("cy"),
          "(vertices (h, w, 3), normals (h, w, 3), normal_ok (h, w) uint8, gray_grads (h*w, 3), points (M, 3), "
          "point_gray (M,)) of one pyramid level.");
  mod.def("normal_equations", &normal_equations, py::arg("points"), py::arg("point_gray"), py::arg("ref_vertices"),
          py::arg("ref_normals"), py::arg("ref_normal_ok"), py::arg("ref_depth"), py::arg("ref_gray_grads"),
          py::arg("ref_from_source"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
          py::arg("max_pair_distance_m"), py::arg("huber_depth_m"), py::arg("huber_color"), py::arg("color_weight"),
          py::arg("inlier_threshold_m"), py::arg("want_residuals") = false,
          "(A (6, 6), g (6,), n_geo, n_col, n_inliers, inlier_sq_sum, r_geo | None, r_col | None) of one level.");
  mod.def("gauss_newton", &gauss_newton, py::arg("points"), py::arg("point_gray"), py::arg("ref_vertices"),
          py::arg("ref_normals"), py::arg("ref_normal_ok"), py::arg("ref_depth"), py::arg("ref_gray_grads"),
          py::arg("ref_from_source"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
          py::arg("max_pair_distance_m"), py::arg("huber_depth_m"), py::arg("huber_color"), py::arg("color_weight"),
          py::arg("inlier_threshold_m"), py::arg("iterations"), py::arg("step_tolerance"),
          "(ref_from_source (4, 4), steps, well_posed): Gauss-Newton at one level.");
  mod.def("brightness_affine", &brightness_affine, py::arg("points"), py::arg("point_gray"), py::arg("ref_depth"),
          py::arg("ref_gray_grads"), py::arg("ref_from_source"), py::arg("fx"), py::arg("fy"), py::arg("cx"),
          py::arg("cy"), py::arg("max_pair_distance_m"), py::arg("huber_color"), py::arg("iterations"),
          py::arg("min_pairs"), py::arg("gain_min"), py::arg("gain_max"),
          "(a, b): the affine brightness fit a * source gray + b ~ reference gray at one level.");
}
