// Native CPU Gaussian rasterizer (forward + hand-written backward), the fast twin of
// mapper/slam/_raster_ref.py::rasterize_camera_ref. The math is fixed in docs/ARCHITECTURE.md:
//   cull z <= 0.01; EWA J cov J^T + 0.3 I; q <= 9; alpha = min(0.99, o exp(-q/2)), skipped below 1/255;
//   front to back by camera z (ties by index); stop *before* a Gaussian when T (1 - alpha) < 1e-4;
//   color = sum w c, depth = sum w z, silhouette = sum w, w = alpha T, background 0.
//
// Layout: per-Gaussian preprocessing (double precision so thin Gaussians keep their conic), one global depth
// sort, counting-sort binning into 64x16 tiles (each tile list is then depth ordered), all in one OpenMP team;
// then per-tile compositing, parallel over tiles. Inside a tile the loop is Gaussian-outer, pixel-inner over
// (Gaussian box intersect tile): every pixel still sees the Gaussians front to back, and the backward sums a
// Gaussian's gradient over its pixels in registers before one write to that (tile, Gaussian) pair's own row
// (no races, no atomics; rows in pair order, so a tile writes one block); the chain rule then gathers and adds
// each Gaussian's rows in tile order, so results do not
// depend on the thread count. The tile kernels are compiled for AVX2 + FMA and for plain SSE2
// (raster_tiles.inc), picked at load.
//
// Memory is O(N + Gaussian-tile pairs + pixels), never N x pixels.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <immintrin.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

// Keep in sync with mapper/slam/_project.py.
constexpr double kNear = 0.01;
constexpr double kLowpass = 0.3;
constexpr float kMaxAlpha = 0.99f;
constexpr float kMinAlpha = 1.0f / 255.0f;
constexpr float kMinT = 1e-4f;
constexpr float kMaxQ = 9.0f;
// Wide tiles: a splat whose box straddles a tile column boundary is evaluated once per tile on each of its rows,
// so fewer column boundaries means fewer evaluations (measured at 160x120 / 20k: 16x16 7.9 ms, 32x16 7.0,
// 64x16 6.6, 128x16 6.3 forward+backward on 2 threads); 64 x 16 keeps a tile's buffers (32 KB) in L1.
constexpr int kTileW = 64;
constexpr int kTileH = 16;
constexpr int kTilePx = kTileW * kTileH;
constexpr int kTilePad = kTilePx + 8;

using farray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// One visible Gaussian after projection, stored in depth order (index = sorted rank).
struct Splat {
  float mx, my;          // mean2d, px
  float ca, cb, cc;      // conic = inverse of cov2d: q = ca dx^2 + 2 cb dx dy + cc dy^2
  float opacity;
  float z;               // camera z of the mean, metres
  float r, g, b;
  int32_t u0, u1, v0, v1;  // inclusive pixel box (clipped to the image) outside which alpha < 1/255 or q > 9
  int32_t id;            // original Gaussian index
  // Positive definite: q <= qcut = min(9, 2 ln(255 o)) is exactly the reference's (q <= 9 and alpha >= 1/255),
  // decided on q alone. Otherwise qcut = 9 and alpha is tested as the reference does.
  float qcut;
  int32_t pd;
  // walk: exp(-q/2) may be stepped down the rows by a product (raster_tiles.inc, RowWalk): positive definite with
  // correlation^2 = B^2 / (A C) <= 3/4, so over the box (and the 7 masked lanes past it) exp(-q/2) and the row
  // ratios stay far inside float's range (q below ~140, ratio exponents below ~45).
  int32_t walk;
};

struct Camera {
  double fx, fy, cx, cy;
  int width, height;
  int tiles_x() const { return (width + kTileW - 1) / kTileW; }
  int tiles_y() const { return (height + kTileH - 1) / kTileH; }
};

// A buffer that every element of is written before it is read: resize skips std::vector's zero fill (a few
// MB per render at 20k Gaussians, comparable with the sort).
template <class T>
class Uninit {
 public:
  void resize(size_t n) {
    data_.reset(new T[n]);  // default-initialised: no fill for trivial T
    size_ = n;
  }
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  size_t size() const { return size_; }
  T& operator[](size_t i) { return data_[i]; }
  const T& operator[](size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  size_t size_ = 0;
};

// Which compiled copy of the tile kernels runs (raster_tiles.inc).
enum class Isa { kGeneric, kAvx2 };

Isa detect_isa() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") ? Isa::kAvx2 : Isa::kGeneric;
}
std::atomic<Isa> g_isa{detect_isa()};  // changed only by set_isa (tests); read once per render

const char* isa_name(Isa isa) { return isa == Isa::kAvx2 ? "avx2" : "generic"; }

// Everything the backward needs from the forward; owned by the Python autograd context.
struct ForwardState {
  Camera cam{};
  int64_t n = 0;
  Uninit<Splat> splats;               // visible Gaussians, depth order
  std::vector<int64_t> tile_offsets;  // (tiles + 1), into pairs
  Uninit<int32_t> pairs;              // splat ranks, per tile, front to back
  // The backward writes one row of 2D gradients per pair, in pair order: each tile's rows are one contiguous
  // block, written as the tile is walked (rows laid out by Gaussian index scattered ~1 MB of writes over the
  // cache; at 160x120 / 20k the tile phase went 7.4 -> 2.9 ms, best wall of 25 on a loaded machine, and the whole
  // backward's CPU time 6.7 -> 5.4 ms). Gaussian i's pairs are row_pair[gauss_offsets[i] .. gauss_offsets[i + 1]],
  // in tile order (none when culled), which the chain rule gathers.
  std::vector<int64_t> gauss_offsets;  // (n + 1)
  Uninit<int32_t> row_pair;           // (pairs) pair slot of each Gaussian's rows
  Uninit<float> t_final;              // (H W) transmittance after the last contribution
  Uninit<int32_t> last;               // (H W) position in the tile list of the last contribution, -1 = none
  int num_threads = 1;
  // World-frame isotropic input (forward_world_isotropic): the camera-frame means, covariances (s^2 I) and
  // opacities the kernel derived, kept for the backward, and the rotation camera_from_world[:3, :3] (row-major).
  bool world = false;
  Uninit<float> w_means_cam, w_cov, w_opac;
  double w_rot[9] = {};
  Isa isa = Isa::kGeneric;  // the backward runs the same kernels as the forward did
  double ms_project = 0, ms_sort_bin = 0, ms_composite = 0;  // forward phase timings, for the benchmark
  mutable double ms_backward_tiles = 0, ms_chain = 0;         // the last backward's, likewise
  int64_t num_pairs() const { return static_cast<int64_t>(pairs.size()); }
};

// 8-lane vectors (GCC vector extensions) for the tile kernels in native/raster_tiles.inc.
// aligned(4): chunks start at any pixel of a tile row, so loads and stores through these types are unaligned.
typedef float v8f __attribute__((vector_size(32), __may_alias__, aligned(4)));
typedef int32_t v8i __attribute__((vector_size(32), __may_alias__, aligned(4)));
typedef int64_t v4l __attribute__((vector_size(32), __may_alias__, aligned(4)));

// Per-Gaussian gradient w.r.t. the 2D quantities: one row of these per Gaussian-tile pair.
enum : int { kGMx, kGMy, kGA, kGB, kGC, kGOp, kGR, kGG, kGBl, kGZ, kG2D };

void check_shape(const farray& a, std::initializer_list<int64_t> shape, const char* name) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  int k = 0;
  for (int64_t d : shape) {
    if (!ok) break;
    ok = d < 0 || a.shape(k) == d;
    ++k;
  }
  if (!ok) {
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += std::to_string(a.shape(i)) + (i + 1 < a.ndim() ? ", " : "");
    throw std::invalid_argument(std::string(name) + " has shape " + got + "), expected a different shape");
  }
}

int resolve_threads(int num_threads) { return num_threads > 0 ? num_threads : omp_get_max_threads(); }

// Projection, culling and pixel box of Gaussian i. Returns false when it can never contribute.
bool project_one(const Camera& cam, const float* m, const float* cv, const float* col, float op, int32_t i,
                 Splat& s) {
  const double x = m[0], y = m[1], z = m[2];
  if (!(z > kNear)) return false;  // also drops NaN
  const double iz = 1.0 / z;
  const double j00 = cam.fx * iz, j02 = -cam.fx * x * iz * iz;
  const double j11 = cam.fy * iz, j12 = -cam.fy * y * iz * iz;
  // T = J cov (2x3), cov used as given (not symmetrised), exactly like the reference's jac @ cov @ jac^T.
  const double t00 = j00 * cv[0] + j02 * cv[6], t01 = j00 * cv[1] + j02 * cv[7], t02 = j00 * cv[2] + j02 * cv[8];
  const double t11 = j11 * cv[4] + j12 * cv[7], t12 = j11 * cv[5] + j12 * cv[8];
  const double a = t00 * j00 + t02 * j02 + kLowpass;
  const double b = t01 * j11 + t02 * j12;  // cov2d[0, 1], the entry the reference reads
  const double c = t11 * j11 + t12 * j12 + kLowpass;
  const double det = a * c - b * b;
  if (!(det > 0.0)) return false;  // the reference skips det <= 0
  const double mx = cam.fx * x * iz + cam.cx, my = cam.fy * y * iz + cam.cy;
  if (!std::isfinite(mx) || !std::isfinite(my)) return false;  // q is NaN: the reference skips it too
  s.mx = static_cast<float>(mx);
  s.my = static_cast<float>(my);
  s.ca = static_cast<float>(c / det);
  s.cb = static_cast<float>(-b / det);
  s.cc = static_cast<float>(a / det);
  s.opacity = op;
  s.z = static_cast<float>(z);
  s.r = col[0];
  s.g = col[1];
  s.b = col[2];
  s.id = i;
  const double w1 = cam.width - 1, h1 = cam.height - 1;
  double u0, u1, v0, v1;
  if (a > 0.0) {
    // Positive definite. alpha >= 1/255 needs o exp(-q/2) >= 1/255, i.e. q <= 2 ln(255 o); with q <= 9 the
    // 3-sigma test. The exact bounding box of {q <= Q} has half-widths sqrt(Q a), sqrt(Q c) (cov2d entries),
    // tighter than the max-eigenvalue radius and still exact. A small margin absorbs float rounding.
    if (!(op >= kMinAlpha)) return false;
    // 2 ln(255 o) >= 9 from o >= e^4.5 / 255 = 0.353 on (most of a map): the log only below, with a margin.
    const double o255 = 255.0 * static_cast<double>(op);
    const double qcut = o255 >= 90.1 ? static_cast<double>(kMaxQ)
                                     : std::min(static_cast<double>(kMaxQ), 2.0 * std::log(o255));
    const double qmax = qcut * (1.0 + 1e-3) + 1e-3;  // the box's margin; draws are decided on qcut itself
    s.qcut = static_cast<float>(qcut);
    s.pd = 1;
    {
      const double fa = s.ca, fb = s.cb, fc = s.cc;  // the float conic the kernels evaluate
      s.walk = fa > 0.0 && fc > 0.0 && 4.0 * fb * fb <= 3.0 * fa * fc;
    }
    const double ex = std::sqrt(qmax * a), ey = std::sqrt(qmax * c);
    u0 = std::ceil(mx - ex);
    u1 = std::floor(mx + ex);
    v0 = std::ceil(my - ey);
    v1 = std::floor(my + ey);
  } else {
    s.qcut = kMaxQ;
    s.pd = 0;
    s.walk = 0;
    // det > 0 with a < 0: negative definite (only from a non-PSD cov_cam). q <= 0 everywhere, so the
    // reference lets it touch every pixel; do the same rather than guess.
    u0 = 0;
    u1 = w1;
    v0 = 0;
    v1 = h1;
  }
  u0 = std::max(u0, 0.0);
  v0 = std::max(v0, 0.0);
  u1 = std::min(u1, w1);
  v1 = std::min(v1, h1);
  if (!(u0 <= u1) || !(v0 <= v1)) return false;  // off-screen
  s.u0 = static_cast<int32_t>(u0);
  s.u1 = static_cast<int32_t>(u1);
  s.v0 = static_cast<int32_t>(v0);
  s.v1 = static_cast<int32_t>(v1);
  return true;
}

// Number of tiles a splat's pixel box touches.
inline int64_t tile_count(const Splat& s) {
  return static_cast<int64_t>(s.v1 / kTileH - s.v0 / kTileH + 1) * (s.u1 / kTileW - s.u0 / kTileW + 1);
}

// [begin, end) of chunk c of n items split into nchunks contiguous chunks.
inline int64_t chunk_begin(int64_t n, int c, int nchunks) { return n * c / nchunks; }

// Stable LSD radix sort of (key, val) by key, 3 passes of 11 bits. Ties keep their input order.
void radix_sort(std::vector<uint32_t>& key, std::vector<uint32_t>& val) {
  const size_t nv = key.size();
  std::vector<uint32_t> key2(nv), val2(nv);
  for (int shift = 0; shift < 33; shift += 11) {
    size_t count[2048] = {};
    for (size_t k = 0; k < nv; ++k) ++count[(key[k] >> shift) & 2047u];
    size_t sum = 0;
    for (size_t& c : count) {
      const size_t here = c;
      c = sum;
      sum += here;
    }
    for (size_t k = 0; k < nv; ++k) {
      const size_t dst = count[(key[k] >> shift) & 2047u]++;
      key2[dst] = key[k];
      val2[dst] = val[k];
    }
    key.swap(key2);
    val.swap(val2);
  }
}

std::shared_ptr<ForwardState> preprocess_and_bin(const Camera& cam, int64_t n, const float* means, const float* cov,
                                                 const float* colors, const float* opac, int threads) {
  const auto t0 = std::chrono::steady_clock::now();
  auto st = std::make_shared<ForwardState>();
  ForwardState& S = *st;
  S.cam = cam;
  S.n = n;
  S.num_threads = threads;
  S.isa = g_isa.load();
  const int tx = cam.tiles_x(), ntiles = tx * cam.tiles_y();
  Uninit<Splat> tmp;
  tmp.resize(static_cast<size_t>(n));
  std::vector<uint8_t> vis(static_cast<size_t>(n));
  S.gauss_offsets.assign(static_cast<size_t>(n) + 1, 0);
  S.tile_offsets.assign(static_cast<size_t>(ntiles) + 1, 0);
  std::vector<uint32_t> key, val;
  // Each phase splits its items into `threads` contiguous chunks, handled in chunk order wherever order matters,
  // so the result is the same for every thread count: chunk c's share of each tile list follows chunk c - 1's.
  std::vector<int64_t> chunk_vis(threads + 1, 0), chunk_rows(threads + 1, 0);
  std::vector<int64_t> chunk_tile(static_cast<size_t>(threads) * ntiles, 0);  // per chunk, pairs per tile
  std::chrono::steady_clock::time_point t1;
  bool too_many = false;
  // An exception must not leave an OpenMP region (that aborts the process): the allocations in the `single`
  // blocks park theirs here, the later phases skip, and it is rethrown after the region.
  std::exception_ptr error;
  // One team for the whole preprocessing; a fork per phase costs more than a phase at 20k Gaussians.
#pragma omp parallel num_threads(threads)
  {
    const int c = omp_get_thread_num(), nc = omp_get_num_threads();
    // Phase 1, chunks of Gaussians: project, count the visible ones and their tile rows.
    {
      const int64_t i0 = chunk_begin(n, c, nc), i1 = chunk_begin(n, c + 1, nc);
      int64_t nvis = 0, rows = 0;
      for (int64_t i = i0; i < i1; ++i) {
        vis[i] = project_one(cam, means + 3 * i, cov + 9 * i, colors + 3 * i, opac[i], static_cast<int32_t>(i), tmp[i]);
        if (vis[i]) {
          ++nvis;
          rows += tile_count(tmp[i]);
        }
        S.gauss_offsets[i + 1] = rows;  // chunk-local for now
      }
      chunk_vis[c + 1] = nvis;
      chunk_rows[c + 1] = rows;
    }
#pragma omp barrier
#pragma omp single
    {
      t1 = std::chrono::steady_clock::now();
      for (int k = 0; k < nc; ++k) {
        chunk_vis[k + 1] += chunk_vis[k];
        chunk_rows[k + 1] += chunk_rows[k];
      }
      try {
        key.resize(static_cast<size_t>(chunk_vis[nc]));
        val.resize(static_cast<size_t>(chunk_vis[nc]));
      } catch (...) {
        error = std::current_exception();
      }
    }  // implicit barrier
    // Phase 2, same chunks: global row offsets, and sort keys in index order. z > 0.01, so its float bits order
    // like the value; the stable radix sort over index order keeps ties in index order, as the reference does.
    if (!error) {
      const int64_t i0 = chunk_begin(n, c, nc), i1 = chunk_begin(n, c + 1, nc);
      const int64_t row_base = chunk_rows[c];
      int64_t out = chunk_vis[c];
      for (int64_t i = i0; i < i1; ++i) {
        S.gauss_offsets[i + 1] += row_base;
        if (!vis[i]) continue;
        uint32_t zb;
        std::memcpy(&zb, &tmp[i].z, sizeof zb);
        key[out] = zb;
        val[out] = static_cast<uint32_t>(i);
        ++out;
      }
    }
#pragma omp barrier
#pragma omp single
    if (!error) try {
      radix_sort(key, val);
      S.splats.resize(key.size());
    } catch (...) {
      error = std::current_exception();
    }  // implicit barrier
    const int64_t nv = error ? 0 : static_cast<int64_t>(key.size());
    const int64_t k0 = chunk_begin(nv, c, nc), k1 = chunk_begin(nv, c + 1, nc);
    // Phase 3, chunks of splats in depth order: gather, and count each chunk's pairs per tile.
    {
      int64_t* counts = chunk_tile.data() + static_cast<size_t>(c) * ntiles;
      for (int64_t k = k0; k < k1; ++k) {
        const Splat& s = S.splats[k] = tmp[val[k]];
        for (int y = s.v0 / kTileH; y <= s.v1 / kTileH; ++y)
          for (int x = s.u0 / kTileW; x <= s.u1 / kTileW; ++x) ++counts[y * tx + x];
      }
    }
#pragma omp barrier
#pragma omp single
    {
      // Tile t's list is chunk 0's splats in t, then chunk 1's, ...: turn counts into each chunk's start.
      int64_t total = 0;
      for (int t = 0; t < ntiles; ++t) {
        S.tile_offsets[t] = total;
        for (int k = 0; k < nc; ++k) {
          int64_t& cnt = chunk_tile[static_cast<size_t>(k) * ntiles + t];
          const int64_t here = cnt;
          cnt = total;
          total += here;
        }
      }
      S.tile_offsets[ntiles] = total;
      too_many = total > std::numeric_limits<int32_t>::max();
      if (!too_many && !error) try {
        S.pairs.resize(static_cast<size_t>(total));
        S.row_pair.resize(static_cast<size_t>(total));
      } catch (...) {
        error = std::current_exception();
      }
    }  // implicit barrier
    // Phase 4, same chunks: fill the tile lists (depth order within each) and each pair's gradient row.
    if (!too_many && !error) {
      int64_t* cursor = chunk_tile.data() + static_cast<size_t>(c) * ntiles;
      for (int64_t k = k0; k < k1; ++k) {
        const Splat& s = S.splats[k];
        int64_t row = S.gauss_offsets[s.id];
        for (int y = s.v0 / kTileH; y <= s.v1 / kTileH; ++y)
          for (int x = s.u0 / kTileW; x <= s.u1 / kTileW; ++x) {
            const int64_t slot = cursor[y * tx + x]++;
            S.pairs[slot] = static_cast<int32_t>(k);
            S.row_pair[row++] = static_cast<int32_t>(slot);
          }
      }
    }
  }
  if (error) std::rethrow_exception(error);
  if (too_many)
    throw std::length_error("too many Gaussian-tile pairs (" + std::to_string(S.tile_offsets[ntiles]) +
                            ") for one image");
  const auto t2 = std::chrono::steady_clock::now();
  S.ms_project = std::chrono::duration<double, std::milli>(t1 - t0).count();
  S.ms_sort_bin = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return st;
}

// The tile kernels, compiled for two targets; see raster_tiles.inc. The OpenMP loops stay out here, in plain
// functions: GCC mis-handles target-specific code in functions that contain OpenMP regions.
namespace generic {
#include "raster_tiles.inc"
}  // namespace generic
#pragma GCC push_options
#pragma GCC target("avx2,fma")
#define GOSLAM_AVX2 1
namespace avx2 {
#include "raster_tiles.inc"
}  // namespace avx2
#undef GOSLAM_AVX2
#pragma GCC pop_options

using ForwardTileFn = void (*)(ForwardState&, int, float*, float*, float*);
using BackwardTileFn = void (*)(const ForwardState&, int, const float*, const float*, const float*, float*);
ForwardTileFn forward_tile_fn(Isa isa) { return isa == Isa::kAvx2 ? avx2::forward_tile : generic::forward_tile; }
BackwardTileFn backward_tile_fn(Isa isa) { return isa == Isa::kAvx2 ? avx2::backward_tile : generic::backward_tile; }

void composite_forward(ForwardState& st, float* out_color, float* out_depth, float* out_sil) {
  const Camera& cam = st.cam;
  const int ntiles = cam.tiles_x() * cam.tiles_y();
  st.t_final.resize(static_cast<size_t>(cam.width) * cam.height);  // every pixel is some tile's
  st.last.resize(static_cast<size_t>(cam.width) * cam.height);
  const ForwardTileFn tile = forward_tile_fn(st.isa);
#pragma omp parallel for num_threads(st.num_threads) schedule(dynamic, 1)
  for (int t = 0; t < ntiles; ++t) tile(st, t, out_color, out_depth, out_sil);
}

// Chain the 2D gradients through conic -> cov2d -> (J, cov_cam) and mean2d -> means_cam, in double. Walks the
// Gaussians in index order, so its inputs and outputs are read and written sequentially (culled ones get zeros);
// a Gaussian's 2D gradient is the sum of its tiles' rows (gathered: loads, unlike scattered stores, overlap),
// added in tile order whatever the thread count.
void chain_projection(const ForwardState& st, const float* pair_grad, const float* means, const float* cov,
                      float* g_means, float* g_cov, float* g_colors, float* g_opac) {
  const Camera& cam = st.cam;
  // Orphaned worksharing loop: called inside composite_backward's parallel region (one team for the whole
  // backward), it splits the Gaussians over that team.
#pragma omp for schedule(static)
  for (int64_t i = 0; i < st.n; ++i) {
    const int64_t row0 = st.gauss_offsets[i], row1 = st.gauss_offsets[i + 1];
    if (row0 == row1) {  // culled
      std::fill_n(g_means + 3 * i, 3, 0.0f);
      std::fill_n(g_cov + (st.world ? i : 9 * i), st.world ? 1 : 9, 0.0f);
      std::fill_n(g_colors + 3 * i, 3, 0.0f);
      g_opac[i] = 0.0f;
      continue;
    }
    double g[kG2D] = {};
    for (int64_t r = row0; r < row1; ++r) {
      const float* pg = pair_grad + static_cast<int64_t>(st.row_pair[r]) * kG2D;
      for (int c = 0; c < kG2D; ++c) g[c] += pg[c];
    }
    const float* m = means + 3 * i;
    const float* cv = cov + 9 * i;
    g_colors[3 * i] = static_cast<float>(g[kGR]);
    g_colors[3 * i + 1] = static_cast<float>(g[kGG]);
    g_colors[3 * i + 2] = static_cast<float>(g[kGBl]);
    // World-frame input: d/d logit = d/d opacity * o (1 - o), o = the float sigmoid the forward drew with.
    g_opac[i] = st.world ? static_cast<float>(g[kGOp] * st.w_opac[i] * (1.0 - st.w_opac[i]))
                         : static_cast<float>(g[kGOp]);

    const double x = m[0], y = m[1], z = m[2];
    const double iz = 1.0 / z;
    // J = [[j00, 0, j02], [0, j11, j12]]; its zeros written out (the 2x3 products below skip them).
    const double j00 = cam.fx * iz, j02 = -cam.fx * x * iz * iz, j11 = cam.fy * iz, j12 = -cam.fy * y * iz * iz;
    double S[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) S[r][c] = cv[3 * r + c];
    double JS[2][3], JSt[2][3];  // J S and J S^T
    for (int c = 0; c < 3; ++c) {
      JS[0][c] = j00 * S[0][c] + j02 * S[2][c];
      JS[1][c] = j11 * S[1][c] + j12 * S[2][c];
      JSt[0][c] = j00 * S[c][0] + j02 * S[c][2];
      JSt[1][c] = j11 * S[c][1] + j12 * S[c][2];
    }
    const double a = JS[0][0] * j00 + JS[0][2] * j02 + kLowpass;
    const double b = JS[0][1] * j11 + JS[0][2] * j12;
    const double c = JS[1][1] * j11 + JS[1][2] * j12 + kLowpass;
    const double det = a * c - b * b;
    const double id2 = 1.0 / (det * det);
    // conic (A, B, C) = (c, -b, a) / det; reverse mode through the inverse.
    const double gA = g[kGA], gB = g[kGB], gC = g[kGC];
    const double ga = (-c * c * gA + b * c * gB - b * b * gC) * id2;
    const double gb = (2.0 * b * c * gA - (a * c + b * b) * gB + 2.0 * a * b * gC) * id2;
    const double gc = (-b * b * gA + a * b * gB - a * a * gC) * id2;
    // dL/dcov2d as autograd sees it: only [0,0], [0,1] and [1,1] are read, so G = [[ga, gb], [0, gc]] is not
    // symmetric. dL/dcov_cam = J^T G J (each of the 9 entries independent, like autograd of the reference).
    const double J0[3] = {j00, 0.0, j02}, J1[3] = {0.0, j11, j12};
    double GJ0[3], GJ1[3];
    for (int k = 0; k < 3; ++k) {
      GJ0[k] = ga * J0[k] + gb * J1[k];
      GJ1[k] = gc * J1[k];
    }
    if (st.world) {
      // cov = exp(2 l) I: dL/dl = 2 var (sum of the diagonal's gradients, each rounded to float as the
      // camera-frame path hands them to autograd)
      double tr = 0.0;
      for (int r = 0; r < 3; ++r) tr += static_cast<float>(J0[r] * GJ0[r] + J1[r] * GJ1[r]);
      g_cov[i] = static_cast<float>(2.0 * static_cast<double>(cv[0]) * tr);
    } else {
      for (int r = 0; r < 3; ++r)
        for (int k = 0; k < 3; ++k) g_cov[9 * i + 3 * r + k] = static_cast<float>(J0[r] * GJ0[k] + J1[r] * GJ1[k]);
    }
    // dL/dJ = G J S^T + G^T J S; only the entries of J that depend on the mean are needed:
    // (0, 0) = fx / z, (0, 2) = -fx x / z^2, (1, 1) = fy / z, (1, 2) = -fy y / z^2.
    const double gJ00 = ga * JSt[0][0] + gb * JSt[1][0] + ga * JS[0][0];
    const double gJ02 = ga * JSt[0][2] + gb * JSt[1][2] + ga * JS[0][2];
    const double gJ11 = gc * JSt[1][1] + gb * JS[0][1] + gc * JS[1][1];
    const double gJ12 = gc * JSt[1][2] + gb * JS[0][2] + gc * JS[1][2];
    const double fx = cam.fx, fy = cam.fy;
    const double gu = g[kGMx], gv = g[kGMy];
    const double gx = gu * fx * iz - gJ02 * fx * iz * iz;
    const double gy = gv * fy * iz - gJ12 * fy * iz * iz;
    const double gz = g[kGZ] - gu * fx * x * iz * iz - gv * fy * y * iz * iz - gJ00 * fx * iz * iz +
                      gJ02 * 2.0 * fx * x * iz * iz * iz - gJ11 * fy * iz * iz +
                      gJ12 * 2.0 * fy * y * iz * iz * iz;
    if (st.world) {  // means_cam = R m + t: dL/dm = R^T dL/dmeans_cam
      const double* R = st.w_rot;
      const double ga = static_cast<float>(gx), gb = static_cast<float>(gy), gc = static_cast<float>(gz);
      g_means[3 * i] = static_cast<float>(R[0] * ga + R[3] * gb + R[6] * gc);
      g_means[3 * i + 1] = static_cast<float>(R[1] * ga + R[4] * gb + R[7] * gc);
      g_means[3 * i + 2] = static_cast<float>(R[2] * ga + R[5] * gb + R[8] * gc);
    } else {
      g_means[3 * i] = static_cast<float>(gx);
      g_means[3 * i + 1] = static_cast<float>(gy);
      g_means[3 * i + 2] = static_cast<float>(gz);
    }
  }
}

void composite_backward(const ForwardState& st, const float* g_color, const float* g_depth, const float* g_sil,
                        const float* means, const float* cov, float* g_means, float* g_cov, float* g_colors,
                        float* g_opac) {
  const int ntiles = st.cam.tiles_x() * st.cam.tiles_y();
  // One row of 2D gradients per Gaussian-tile pair, each written by the one thread that owns the tile: no
  // per-thread copies to zero and reduce, and the same memory whatever the thread count.
  std::unique_ptr<float[]> pair_grad(new float[static_cast<size_t>(st.num_pairs()) * kG2D]);
  const BackwardTileFn tile = backward_tile_fn(st.isa);
  const auto t0 = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point t1;
#pragma omp parallel num_threads(st.num_threads)
  {
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < ntiles; ++t) tile(st, t, g_color, g_depth, g_sil, pair_grad.get());
    // Implicit barrier of omp for: every slot is written.
#pragma omp master
    t1 = std::chrono::steady_clock::now();
    chain_projection(st, pair_grad.get(), means, cov, g_means, g_cov, g_colors, g_opac);
  }
  st.ms_backward_tiles = std::chrono::duration<double, std::milli>(t1 - t0).count();
  st.ms_chain = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
}

Camera make_camera(double fx, double fy, double cx, double cy, int width, int height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("image size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 && std::isfinite(cx) && std::isfinite(cy)))
    throw std::invalid_argument("intrinsics must be finite with fx, fy > 0");
  return Camera{fx, fy, cx, cy, width, height};
}

// The forward passes' outputs: colour (H, W, 3), depth (H, W) = sum w z, silhouette (H, W) = sum w.
struct RenderImages {
  farray color, depth, sil;
  explicit RenderImages(const Camera& cam)
      : color({static_cast<py::ssize_t>(cam.height), static_cast<py::ssize_t>(cam.width), py::ssize_t{3}}),
        depth({static_cast<py::ssize_t>(cam.height), static_cast<py::ssize_t>(cam.width)}),
        sil({static_cast<py::ssize_t>(cam.height), static_cast<py::ssize_t>(cam.width)}) {}
};

py::tuple forward(const farray& means, const farray& cov, const farray& colors, const farray& opac, double fx,
                  double fy, double cx, double cy, int width, int height, int num_threads) {
  check_shape(means, {-1, 3}, "means_cam");
  const int64_t n = means.shape(0);
  check_shape(cov, {n, 3, 3}, "cov_cam");
  check_shape(colors, {n, 3}, "colors");
  check_shape(opac, {n}, "opacities");
  if (n > std::numeric_limits<int32_t>::max()) throw std::length_error("too many Gaussians");
  const Camera cam = make_camera(fx, fy, cx, cy, width, height);
  const int threads = resolve_threads(num_threads);
  RenderImages out(cam);
  std::shared_ptr<ForwardState> st;
  {
    py::gil_scoped_release nogil;
    st = preprocess_and_bin(cam, n, means.data(), cov.data(), colors.data(), opac.data(), threads);
    const auto t0 = std::chrono::steady_clock::now();
    composite_forward(*st, out.color.mutable_data(), out.depth.mutable_data(), out.sil.mutable_data());
    st->ms_composite = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return py::make_tuple(out.color, out.depth, out.sil, st);
}

py::tuple backward(const std::shared_ptr<ForwardState>& st, const farray& g_color, const farray& g_depth,
                   const farray& g_sil, const farray& means, const farray& cov) {
  const int H = st->cam.height, W = st->cam.width;
  check_shape(g_color, {H, W, 3}, "grad of color");
  check_shape(g_depth, {H, W}, "grad of depth");
  check_shape(g_sil, {H, W}, "grad of silhouette");
  check_shape(means, {st->n, 3}, "means_cam");
  check_shape(cov, {st->n, 3, 3}, "cov_cam");
  const py::ssize_t n = static_cast<py::ssize_t>(st->n);
  farray g_means({n, py::ssize_t{3}}), g_cov({n, py::ssize_t{3}, py::ssize_t{3}}), g_colors({n, py::ssize_t{3}}),
      g_opac({n});
  {
    py::gil_scoped_release nogil;
    composite_backward(*st, g_color.data(), g_depth.data(), g_sil.data(), means.data(), cov.data(),
                       g_means.mutable_data(), g_cov.mutable_data(), g_colors.mutable_data(), g_opac.mutable_data());
  }
  return py::make_tuple(g_means, g_cov, g_colors, g_opac);
}

// The SLAM map's own parameterisation in, gradients for it out (issue 21): world-frame means (N, 3), isotropic
// log-scales (N, 1), colours (N, 3) and opacity logits (N,), with the camera_from_world (4, 4) pose held fixed.
// Per Gaussian, in double: means_cam = R m + t; centres outside the view cone (z <= near_m, |x| > lim_x z or
// |y| > lim_y z, compared in float as the torch twin's mask is) are culled; cov_cam = exp(2 log_scale) I; opacity
// = sigmoid(logit). Then the same projection, binning and tiles as `forward`. This replaces, per step, the torch
// twin's view mask, the index_select gathers and their scatter-back, the (N, 3, 3) covariance and its gradient:
// ~4 ms of a ~21 ms mapping step at 160x120 / 20k Gaussians (bench/RESULTS.md bench_map_step).
py::tuple forward_world_isotropic(const farray& means_w, const farray& log_scales, const farray& colors,
                                  const farray& logits, const farray& camera_from_world, double lim_x, double lim_y,
                                  double near_m, double fx, double fy, double cx, double cy, int width, int height,
                                  int num_threads) {
  check_shape(means_w, {-1, 3}, "means_world");
  const int64_t n = means_w.shape(0);
  check_shape(log_scales, {n, 1}, "log_scales");
  check_shape(colors, {n, 3}, "colors");
  check_shape(logits, {n}, "opacity_logits");
  check_shape(camera_from_world, {4, 4}, "camera_from_world");
  if (n > std::numeric_limits<int32_t>::max()) throw std::length_error("too many Gaussians");
  const Camera cam = make_camera(fx, fy, cx, cy, width, height);
  const int threads = resolve_threads(num_threads);
  RenderImages out(cam);
  std::shared_ptr<ForwardState> st;
  {
    py::gil_scoped_release nogil;
    const auto t_prep = std::chrono::steady_clock::now();
    const float* P = camera_from_world.data();
    double rot[9], tr[3];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) rot[3 * r + c] = P[4 * r + c];
      tr[r] = P[4 * r + 3];
    }
    Uninit<float> mc, cov, op;
    mc.resize(static_cast<size_t>(3 * n));
    cov.resize(static_cast<size_t>(9 * n));
    op.resize(static_cast<size_t>(n));
    const float* m = means_w.data();
    const float* ls = log_scales.data();
    const float* lg = logits.data();
    const float flx = static_cast<float>(lim_x), fly = static_cast<float>(lim_y), fnear = static_cast<float>(near_m);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int64_t i = 0; i < n; ++i) {
      const double x = m[3 * i], y = m[3 * i + 1], z = m[3 * i + 2];
      float* o = mc.data() + 3 * i;
      o[0] = static_cast<float>(rot[0] * x + rot[1] * y + rot[2] * z + tr[0]);
      o[1] = static_cast<float>(rot[3] * x + rot[4] * y + rot[5] * z + tr[1]);
      o[2] = static_cast<float>(rot[6] * x + rot[7] * y + rot[8] * z + tr[2]);
      // NaN z: project_one drops it (culled), and the chain rule then gives it zero gradients.
      if (!(o[2] > fnear && std::fabs(o[0]) <= flx * o[2] && std::fabs(o[1]) <= fly * o[2]))
        o[2] = std::numeric_limits<float>::quiet_NaN();
      // float exp, as the torch twin's exp(2 log_scales) and sigmoid are (a double exp each was 0.4 ms a render
      // at 20k Gaussians)
      const float var = std::exp(2.0f * ls[i]);
      float* cv = cov.data() + 9 * i;
      for (int k = 0; k < 9; ++k) cv[k] = 0.0f;
      cv[0] = cv[4] = cv[8] = var;
      op[i] = 1.0f / (1.0f + std::exp(-lg[i]));
    }
    const double ms_prep =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_prep).count();
    st = preprocess_and_bin(cam, n, mc.data(), cov.data(), colors.data(), op.data(), threads);
    st->ms_project += ms_prep;  // the world -> camera step is part of the per-Gaussian projection
    st->world = true;
    std::copy(rot, rot + 9, st->w_rot);
    st->w_means_cam = std::move(mc);
    st->w_cov = std::move(cov);
    st->w_opac = std::move(op);
    const auto t0 = std::chrono::steady_clock::now();
    composite_forward(*st, out.color.mutable_data(), out.depth.mutable_data(), out.sil.mutable_data());
    st->ms_composite = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return py::make_tuple(out.color, out.depth, out.sil, st);
}

py::tuple backward_world_isotropic(const std::shared_ptr<ForwardState>& st, const farray& g_color,
                                   const farray& g_depth, const farray& g_sil) {
  if (!st->world) throw std::invalid_argument("state is not from forward_world_isotropic");
  const int H = st->cam.height, W = st->cam.width;
  check_shape(g_color, {H, W, 3}, "grad of color");
  check_shape(g_depth, {H, W}, "grad of depth");
  check_shape(g_sil, {H, W}, "grad of silhouette");
  const int64_t n = st->n;
  const py::ssize_t pn = static_cast<py::ssize_t>(n);
  farray g_means({pn, py::ssize_t{3}}), g_ls({pn, py::ssize_t{1}}), g_colors({pn, py::ssize_t{3}}), g_logits({pn});
  {
    py::gil_scoped_release nogil;
    // chain_projection writes the world-frame gradients itself (st->world): means (N, 3), log_scales (N, 1) in
    // the covariance slot, logits (N,) in the opacity slot
    composite_backward(*st, g_color.data(), g_depth.data(), g_sil.data(), st->w_means_cam.data(), st->w_cov.data(),
                       g_means.mutable_data(), g_ls.mutable_data(), g_colors.mutable_data(),
                       g_logits.mutable_data());
  }
  return py::make_tuple(g_means, g_ls, g_colors, g_logits);
}

}  // namespace

PYBIND11_MODULE(_native_ext, mod) {
  mod.doc() = "Native CPU Gaussian rasterizer (OpenMP over 64x16 tiles); see splatraster/_native.py";
  mod.attr("TILE_W") = kTileW;
  mod.attr("TILE_H") = kTileH;
  py::class_<ForwardState, std::shared_ptr<ForwardState>>(mod, "ForwardState")
      .def_property_readonly("num_visible", [](const ForwardState& s) { return s.splats.size(); })
      .def_property_readonly("num_pairs", &ForwardState::num_pairs)
      .def_readonly("num_threads", &ForwardState::num_threads)
      .def_property_readonly("isa", [](const ForwardState& s) { return std::string(isa_name(s.isa)); })
      .def_property_readonly("timings_ms", [](const ForwardState& s) {
        py::dict d;
        d["project"] = s.ms_project;
        d["sort_bin"] = s.ms_sort_bin;
        d["composite"] = s.ms_composite;
        d["backward_tiles"] = s.ms_backward_tiles;  // 0 until a backward ran
        d["chain"] = s.ms_chain;
        return d;
      });
  mod.def("forward", &forward, py::arg("means_cam"), py::arg("cov_cam"), py::arg("colors"), py::arg("opacities"),
          py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width"), py::arg("height"),
          py::arg("num_threads") = 0,
          "Render. Returns (color (H, W, 3), depth (H, W), silhouette (H, W), state for backward); float32.");
  mod.def("backward", &backward, py::arg("state"), py::arg("grad_color"), py::arg("grad_depth"),
          py::arg("grad_silhouette"), py::arg("means_cam"), py::arg("cov_cam"),
          "Gradients (means_cam (N, 3), cov_cam (N, 3, 3), colors (N, 3), opacities (N,)) of the forward in state.");
  mod.def("forward_world_isotropic", &forward_world_isotropic, py::arg("means_world"), py::arg("log_scales"),
          py::arg("colors"), py::arg("opacity_logits"), py::arg("camera_from_world"), py::arg("lim_x"),
          py::arg("lim_y"), py::arg("near_m"), py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"),
          py::arg("width"), py::arg("height"), py::arg("num_threads") = 0,
          "Render world-frame isotropic Gaussians, culled to the view cone. Returns (color, depth, silhouette, state).");
  mod.def("backward_world_isotropic", &backward_world_isotropic, py::arg("state"), py::arg("grad_color"),
          py::arg("grad_depth"), py::arg("grad_silhouette"),
          "Gradients (means_world (N, 3), log_scales (N, 1), colors (N, 3), opacity_logits (N,)) of that forward.");
  mod.def("isa", []() { return std::string(isa_name(g_isa.load())); },
          "Which compiled copy of the tile kernels renders: 'avx2' (AVX2 + FMA) or 'generic' (SSE2, no FMA).");
  mod.def(
      "set_isa",
      [](const std::string& name) {
        const Isa best = detect_isa();
        if (name == "generic") {
          g_isa = Isa::kGeneric;
        } else if (name == "avx2" || name == "auto") {
          if (name == "avx2" && best != Isa::kAvx2) throw std::invalid_argument("this CPU has no AVX2 + FMA");
          g_isa = best;
        } else {
          throw std::invalid_argument("isa must be 'auto', 'avx2' or 'generic', got '" + name + "'");
        }
      },
      py::arg("name"), "Pick the tile kernels for later renders (for tests comparing the two copies).");
  mod.def("max_threads", []() { return omp_get_max_threads(); });
}
