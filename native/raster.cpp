// Native CPU Gaussian rasterizer (forward + hand-written backward), the fast twin of
// mapper/slam/_raster_ref.py::rasterize_camera_ref. The math is fixed in docs/ARCHITECTURE.md:
//   cull z <= 0.01; EWA J cov J^T + 0.3 I; q <= 9; alpha = min(0.99, o exp(-q/2)), skipped below 1/255;
//   front to back by camera z (ties by index); stop *before* a Gaussian when T (1 - alpha) < 1e-4;
//   color = sum w c, depth = sum w z, silhouette = sum w, w = alpha T, background 0.
//
// Layout: per-Gaussian preprocessing (parallel, double precision so thin Gaussians keep their conic),
// one global depth sort, counting-sort binning into 16x16 tiles (each tile list is then depth ordered),
// and per-tile compositing parallelised over tiles with OpenMP. Inside a tile the loop is Gaussian-outer,
// pixel-inner over (Gaussian box intersect tile): every pixel still sees the Gaussians front to back, and
// the backward can sum a Gaussian's gradient over its pixels in registers before one write per
// (thread, Gaussian) into a per-thread buffer (no races, no atomics), reduced at the end.
//
// Memory is O(N + Gaussian-tile pairs + pixels), never N x pixels.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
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
constexpr int kTile = 16;
constexpr int kTilePx = kTile * kTile;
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
};

struct Camera {
  double fx, fy, cx, cy;
  int width, height;
  int tiles_x() const { return (width + kTile - 1) / kTile; }
  int tiles_y() const { return (height + kTile - 1) / kTile; }
};

// Everything the backward needs from the forward; owned by the Python autograd context.
struct ForwardState {
  Camera cam{};
  int64_t n = 0;
  std::vector<Splat> splats;          // visible Gaussians, depth order
  std::vector<int64_t> tile_offsets;  // (tiles + 1), into pairs
  std::vector<int32_t> pairs;         // splat ranks, per tile, front to back
  // The backward writes one row of 2D gradients per pair; rows are laid out by Gaussian index (Gaussian i owns
  // rows gauss_offsets[i] .. gauss_offsets[i + 1], one per tile it touches, none when culled) so that the chain
  // rule reads them, and its inputs and outputs, sequentially.
  std::vector<int64_t> gauss_offsets;  // (n + 1)
  std::vector<int32_t> pair_rows;      // (pairs) row of each pair
  std::vector<float> t_final;         // (H W) transmittance after the last contribution
  std::vector<int32_t> last;          // (H W) position in the tile list of the last contribution, -1 = none
  int num_threads = 1;
  double ms_project = 0, ms_sort_bin = 0, ms_composite = 0;  // forward phase timings, for the benchmark
  int64_t num_pairs() const { return static_cast<int64_t>(pairs.size()); }
};

// 8-lane float vectors (GCC vector extensions): AVX in the avx2 clone, SSE pairs in the default one. Compiled
// with -ffp-contract=off, so every lane of every clone rounds exactly like every other: forward and backward
// take bit-identical decisions whatever the build picks.
// Every helper taking or returning a vector is force-inlined: an out-of-line call from the avx2 clone into a
// default-target helper would pass 32-byte vectors under two different ABIs (what -Wpsabi warns about); the -O1/-O2
// build rendered garbage before this.
#define VINLINE inline __attribute__((always_inline))
// aligned(4): chunks start at any pixel of a tile row (a splat box of up to 8 px is one chunk, not two), so
// loads and stores through these types are unaligned (vmovups).
typedef float v8f __attribute__((vector_size(32), __may_alias__, aligned(4)));
typedef int32_t v8i __attribute__((vector_size(32), __may_alias__, aligned(4)));

// Broadcast through a shuffle: GCC turns it into one vbroadcastss, where the 8-element initialiser became a chain
// of vinsertps rebuilt on every use.
VINLINE v8f splat8(float x) { return __builtin_shuffle(v8f{x}, v8i{}); }
VINLINE v8i splat8i(int32_t x) { return __builtin_shuffle(v8i{x}, v8i{}); }
VINLINE v8f select8(v8i m, v8f a, v8f b) { return m ? a : b; }
typedef int64_t v4l __attribute__((vector_size(32), __may_alias__, aligned(4)));
VINLINE float hsum8(v8f v) {  // shuffle tree: 3 adds instead of 8 lane extractions
  v += __builtin_shuffle(v, v8i{4, 5, 6, 7, 0, 1, 2, 3});
  v += __builtin_shuffle(v, v8i{2, 3, 0, 1, 6, 7, 4, 5});
  v += __builtin_shuffle(v, v8i{1, 0, 3, 2, 5, 4, 7, 6});
  return v[0];
}
VINLINE bool any8(v8i m) {
  const v4l x = (v4l)m;
  return (x[0] | x[1] | x[2] | x[3]) != 0;
}

// exp for x in [-87.3, 88.3] (clamped), about 1 ulp: Cody-Waite range reduction + the Cephes expf polynomial.
// Our own so forward and backward (and both clones) agree bit for bit; glibc's may vectorise differently.
VINLINE v8f exp8(v8f x) {
  x = x < splat8(-87.3f) ? splat8(-87.3f) : x;
  x = x > splat8(88.3f) ? splat8(88.3f) : x;
  const v8f magic = splat8(12582912.0f);  // 1.5 * 2^23: adding it rounds to an integer in the low mantissa bits
  const v8f t = x * splat8(1.44269504088896341f) + magic;
  const v8f n = t - magic;
  const v8i ni = (v8i)t - (v8i)magic;
  const v8f r = (x - n * splat8(0.693359375f)) - n * splat8(-2.12194440e-4f);
  // Estrin's scheme: the same polynomial as Horner's, in half the dependent steps (the loop is latency bound).
  const v8f r2 = r * r, r4 = r2 * r2;
  const v8f p01 = splat8(1.9875691500e-4f) * r + splat8(1.3981999507e-3f);
  const v8f p23 = splat8(8.3334519073e-3f) * r + splat8(4.1665795894e-2f);
  const v8f p45 = splat8(1.6666665459e-1f) * r + splat8(5.0000001201e-1f);
  const v8f y = ((p45 + r2 * p23) + r4 * p01) * r2 + (r + splat8(1.0f));
  return y * (v8f)((ni + splat8i(127)) << 23);
}

// The one place alpha is evaluated, shared by forward and backward so both take identical decisions.
// Lanes are pixels (u0 + lane, v) of one row. ok = entry the reference would draw (q <= 9, alpha >= 1/255).
struct Alpha8 {
  v8f dx, q, gauss, alpha;
  v8i ok;
};
// A splat's fields broadcast once per (tile, splat), in locals: the tile buffers are written through may_alias
// vector pointers, so fields read from the Splat itself would be reloaded (and re-broadcast) on every row.
struct SplatV {
  v8f mx, ca, cb2, op;
  float my, cc;
};
VINLINE SplatV broadcast(const Splat& s) { return SplatV{splat8(s.mx), splat8(s.ca), splat8(2.0f * s.cb), splat8(s.opacity), s.my, s.cc}; }
VINLINE Alpha8 eval_alpha8(const SplatV& s, v8f u, float dy) {
  Alpha8 a;
  a.dx = u - s.mx;
  const v8f vdy = splat8(dy);
  a.q = s.ca * a.dx * a.dx + s.cb2 * a.dx * vdy + splat8(s.cc * dy * dy);
  a.gauss = exp8(splat8(-0.5f) * a.q);
  const v8f raw = s.op * a.gauss;
  a.alpha = raw < splat8(kMaxAlpha) ? raw : splat8(kMaxAlpha);
  a.ok = (a.q <= splat8(kMaxQ)) & (a.alpha >= splat8(kMinAlpha));
  return a;
}

const v8f kLane = {0, 1, 2, 3, 4, 5, 6, 7};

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
    double qmax = std::min(static_cast<double>(kMaxQ), 2.0 * std::log(255.0 * static_cast<double>(op)));
    qmax = qmax * (1.0 + 1e-3) + 1e-3;
    const double ex = std::sqrt(qmax * a), ey = std::sqrt(qmax * c);
    u0 = std::ceil(mx - ex);
    u1 = std::floor(mx + ex);
    v0 = std::ceil(my - ey);
    v1 = std::floor(my + ey);
  } else {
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
  return static_cast<int64_t>(s.v1 / kTile - s.v0 / kTile + 1) * (s.u1 / kTile - s.u0 / kTile + 1);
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
  const int tx = cam.tiles_x(), ntiles = tx * cam.tiles_y();
  std::vector<Splat> tmp(static_cast<size_t>(n));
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
      key.resize(static_cast<size_t>(chunk_vis[nc]));
      val.resize(static_cast<size_t>(chunk_vis[nc]));
    }  // implicit barrier
    // Phase 2, same chunks: global row offsets, and sort keys in index order. z > 0.01, so its float bits order
    // like the value; the stable radix sort over index order keeps ties in index order, as the reference does.
    {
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
    {
      radix_sort(key, val);
      S.splats.resize(key.size());
    }  // implicit barrier
    const int64_t nv = static_cast<int64_t>(key.size());
    const int64_t k0 = chunk_begin(nv, c, nc), k1 = chunk_begin(nv, c + 1, nc);
    // Phase 3, chunks of splats in depth order: gather, and count each chunk's pairs per tile.
    {
      int64_t* counts = chunk_tile.data() + static_cast<size_t>(c) * ntiles;
      for (int64_t k = k0; k < k1; ++k) {
        const Splat& s = S.splats[k] = tmp[val[k]];
        for (int y = s.v0 / kTile; y <= s.v1 / kTile; ++y)
          for (int x = s.u0 / kTile; x <= s.u1 / kTile; ++x) ++counts[y * tx + x];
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
      if (!too_many) {
        S.pairs.resize(static_cast<size_t>(total));
        S.pair_rows.resize(static_cast<size_t>(total));
      }
    }  // implicit barrier
    // Phase 4, same chunks: fill the tile lists (depth order within each) and each pair's gradient row.
    if (!too_many) {
      int64_t* cursor = chunk_tile.data() + static_cast<size_t>(c) * ntiles;
      for (int64_t k = k0; k < k1; ++k) {
        const Splat& s = S.splats[k];
        int64_t row = S.gauss_offsets[s.id];
        for (int y = s.v0 / kTile; y <= s.v1 / kTile; ++y)
          for (int x = s.u0 / kTile; x <= s.u1 / kTile; ++x) {
            const int64_t slot = cursor[y * tx + x]++;
            S.pairs[slot] = static_cast<int32_t>(k);
            S.pair_rows[slot] = static_cast<int32_t>(row++);
          }
      }
    }
  }
  if (too_many)
    throw std::length_error("too many Gaussian-tile pairs (" + std::to_string(S.tile_offsets[ntiles]) +
                            ") for one image");
  const auto t2 = std::chrono::steady_clock::now();
  S.ms_project = std::chrono::duration<double, std::milli>(t1 - t0).count();
  S.ms_sort_bin = std::chrono::duration<double, std::milli>(t2 - t1).count();
  return st;
}

// Per-tile kernels carry the SIMD clones; the OpenMP loops stay in plain functions, because GCC mis-handles
// target_clones on functions that contain OpenMP regions (the outlined region is cloned too and the -O2 build
// rendered nothing).
__attribute__((target_clones("avx2", "default")))
void forward_tile(ForwardState& st, int t, float* out_color, float* out_depth, float* out_sil) {
  const Camera& cam = st.cam;
  const int W = cam.width, H = cam.height, tx = cam.tiles_x();
  const Splat* splats = st.splats.data();
  const int32_t* pairs = st.pairs.data();
  {
    const int px0 = (t % tx) * kTile, py0 = (t / tx) * kTile;
    const int pw = std::min(kTile, W - px0), ph = std::min(kTile, H - py0);
    // + 8: a chunk starting late in the last row reads (masked) lanes past the tile.
    alignas(32) float T[kTilePad], cr[kTilePad], cg[kTilePad], cb[kTilePad], cd[kTilePad], cs[kTilePad];
    alignas(32) int32_t last[kTilePad], done[kTilePad];
    for (int p = 0; p < kTilePad; ++p) {
      T[p] = 1.0f;
      cr[p] = cg[p] = cb[p] = cd[p] = cs[p] = 0.0f;
      last[p] = -1;
      done[p] = 0;
    }
    int active = pw * ph;
    const int64_t begin = st.tile_offsets[t], end = st.tile_offsets[t + 1];
    for (int64_t k = begin; k < end && active > 0; ++k) {
      const Splat s = splats[pairs[k]];
      const SplatV sv = broadcast(s);
      const v8i vpos = splat8i(static_cast<int32_t>(k - begin));
      const int u0 = std::max(s.u0, px0), u1 = std::min(s.u1, px0 + pw - 1);
      const int v0 = std::max(s.v0, py0), v1 = std::min(s.v1, py0 + ph - 1);
      const v8f c_r = splat8(s.r), c_g = splat8(s.g), c_b = splat8(s.b), c_z = splat8(s.z);
      for (int c0 = u0 - px0; c0 <= u1 - px0; c0 += 8) {  // 8-pixel chunks of the box's tile columns
        const v8f u = splat8(static_cast<float>(px0 + c0)) + kLane;
        const v8i inspan = (u >= splat8(static_cast<float>(u0))) & (u <= splat8(static_cast<float>(u1)));
        for (int v = v0; v <= v1; ++v) {
          const int p = (v - py0) * kTile + c0;
          v8i& dn = *reinterpret_cast<v8i*>(done + p);
          const v8i live = inspan & ~dn;
          if (!any8(live)) continue;
          const Alpha8 a = eval_alpha8(sv, u, static_cast<float>(v) - s.my);
          v8f& vt = *reinterpret_cast<v8f*>(T + p);
          const v8f tn = vt * (splat8(1.0f) - a.alpha);
          v8i draw = live & a.ok;
          const v8i stop = draw & (tn < splat8(kMinT));  // stop before this Gaussian, for good
          if (any8(stop)) {  // rare: once per pixel
            dn |= stop;
            for (int l = 0; l < 8; ++l) active += stop[l];  // stop lanes are -1
            draw &= ~stop;
          }
          const v8f w = select8(draw, a.alpha * vt, splat8(0.0f));
          *reinterpret_cast<v8f*>(cr + p) += w * c_r;
          *reinterpret_cast<v8f*>(cg + p) += w * c_g;
          *reinterpret_cast<v8f*>(cb + p) += w * c_b;
          *reinterpret_cast<v8f*>(cd + p) += w * c_z;
          *reinterpret_cast<v8f*>(cs + p) += w;
          vt = select8(draw, tn, vt);
          v8i& vl = *reinterpret_cast<v8i*>(last + p);
          vl = draw ? vpos : vl;
        }
      }
    }
    for (int v = 0; v < ph; ++v)
      for (int u = 0; u < pw; ++u) {
        const int p = v * kTile + u;
        const int64_t o = static_cast<int64_t>(py0 + v) * W + (px0 + u);
        out_color[3 * o] = cr[p];
        out_color[3 * o + 1] = cg[p];
        out_color[3 * o + 2] = cb[p];
        out_depth[o] = cd[p];
        out_sil[o] = cs[p];
        st.t_final[o] = T[p];
        st.last[o] = last[p];
      }
  }
}

void composite_forward(ForwardState& st, float* out_color, float* out_depth, float* out_sil) {
  const Camera& cam = st.cam;
  const int ntiles = cam.tiles_x() * cam.tiles_y();
  st.t_final.assign(static_cast<size_t>(cam.width) * cam.height, 1.0f);
  st.last.assign(static_cast<size_t>(cam.width) * cam.height, -1);
#pragma omp parallel for num_threads(st.num_threads) schedule(dynamic, 1)
  for (int t = 0; t < ntiles; ++t) forward_tile(st, t, out_color, out_depth, out_sil);
}

// Per-Gaussian gradient w.r.t. the 2D quantities, accumulated per thread.
enum : int { kGMx, kGMy, kGA, kGB, kGC, kGOp, kGR, kGG, kGBl, kGZ, kG2D };

__attribute__((target_clones("avx2", "default")))
void backward_tile(const ForwardState& st, int t, const float* g_color, const float* g_depth, const float* g_sil,
                   float* pair_grad) {
  const Camera& cam = st.cam;
  const int W = cam.width, H = cam.height, tx = cam.tiles_x();
  const Splat* splats = st.splats.data();
  const int32_t* pairs = st.pairs.data();
  {
      const int px0 = (t % tx) * kTile, py0 = (t / tx) * kTile;
      const int pw = std::min(kTile, W - px0), ph = std::min(kTile, H - py0);
      // Per pixel: transmittance after the Gaussian being visited (recovered back to front by dividing by
      // 1 - alpha, as 3DGS does), and acc = sum over later contributions of w_j (c_j . gC + z_j gD + gS).
      alignas(32) float T[kTilePad], acc[kTilePad], gr[kTilePad], gg[kTilePad], gb[kTilePad], gd[kTilePad],
          gs[kTilePad];
      alignas(32) int32_t last[kTilePad];
      for (int p = 0; p < kTilePad; ++p) {
        T[p] = 1.0f;
        acc[p] = gr[p] = gg[p] = gb[p] = gd[p] = gs[p] = 0.0f;
        last[p] = -1;
      }
      int max_last = -1;
      for (int v = 0; v < ph; ++v)
        for (int u = 0; u < pw; ++u) {
          const int p = v * kTile + u;
          const int64_t o = static_cast<int64_t>(py0 + v) * W + (px0 + u);
          T[p] = st.t_final[o];
          gr[p] = g_color[3 * o];
          gg[p] = g_color[3 * o + 1];
          gb[p] = g_color[3 * o + 2];
          gd[p] = g_depth[o];
          gs[p] = g_sil[o];
          last[p] = st.last[o];
          max_last = std::max(max_last, last[p]);
        }
      const int64_t begin = st.tile_offsets[t], end = st.tile_offsets[t + 1];
      const int32_t* rows = st.pair_rows.data();
      // Every row of the tile is written: behind every pixel's last contribution a splat has no gradient here.
      for (int64_t k = begin + max_last + 1; k < end; ++k) std::fill_n(pair_grad + rows[k] * kG2D, kG2D, 0.0f);
      const v8f zero = splat8(0.0f), one = splat8(1.0f);
      for (int pos = max_last; pos >= 0; --pos) {
        const int32_t rank = pairs[begin + pos];
        const Splat s = splats[rank];
        const SplatV sv = broadcast(s);
        const v8i vpos = splat8i(pos);
        const int u0 = std::max(s.u0, px0), u1 = std::min(s.u1, px0 + pw - 1);
        const int v0 = std::max(s.v0, py0), v1 = std::min(s.v1, py0 + ph - 1);
        const v8f c_r = splat8(s.r), c_g = splat8(s.g), c_b = splat8(s.b), c_z = splat8(s.z);
        // With e = dL/dalpha * gauss per pixel (dL/dq = -opacity e / 2), the conic and mean gradients are fixed
        // combinations of the moments of e: sum e dx, e dy, e dx^2, e dx dy, e dy^2 (folded in after the loop).
        v8f e0 = zero, e_x = zero, e_y = zero, e_xx = zero, e_xy = zero, e_yy = zero;
        v8f g_r = zero, g_g = zero, g_bl = zero, g_z = zero;
        v8i any = splat8i(0);
        for (int c0 = u0 - px0; c0 <= u1 - px0; c0 += 8) {
          const v8f u = splat8(static_cast<float>(px0 + c0)) + kLane;
          const v8i inspan = (u >= splat8(static_cast<float>(u0))) & (u <= splat8(static_cast<float>(u1)));
          for (int v = v0; v <= v1; ++v) {
            const int p = (v - py0) * kTile + c0;
            const v8i& vl = *reinterpret_cast<const v8i*>(last + p);
            // Contributed in the forward: before (or at) this pixel's last contribution and drawn.
            const v8i cand = inspan & (vpos <= vl);
            if (!any8(cand)) continue;
            const float dy = static_cast<float>(v) - s.my;
            const Alpha8 a = eval_alpha8(sv, u, dy);
            const v8i m = cand & a.ok;
            any |= m;
            v8f& vt = *reinterpret_cast<v8f*>(T + p);
            v8f& va = *reinterpret_cast<v8f*>(acc + p);
            const v8f pgr = *reinterpret_cast<const v8f*>(gr + p), pgg = *reinterpret_cast<const v8f*>(gg + p);
            const v8f pgb = *reinterpret_cast<const v8f*>(gb + p), pgd = *reinterpret_cast<const v8f*>(gd + p);
            const v8f pgs = *reinterpret_cast<const v8f*>(gs + p);
            const v8f inv_oma = one / (one - a.alpha);  // alpha <= 0.99, so at most 100
            const v8f t_before = vt * inv_oma;
            const v8f w = select8(m, a.alpha * t_before, zero);
            const v8f f = c_r * pgr + c_g * pgg + c_b * pgb + c_z * pgd + pgs;
            const v8f d_alpha = t_before * f - va * inv_oma;
            va = select8(m, va + w * f, va);
            vt = select8(m, t_before, vt);
            g_r += w * pgr;
            g_g += w * pgg;
            g_bl += w * pgb;
            g_z += w * pgd;
            // A clamped alpha carries no gradient (torch.clamp).
            const v8f e = select8(m & (sv.op * a.gauss < splat8(kMaxAlpha)), d_alpha * a.gauss, zero);
            const v8f vdy = splat8(dy);
            const v8f ex = e * a.dx, ey = e * vdy;
            e0 += e;
            e_x += ex;
            e_y += ey;
            e_xx += ex * a.dx;
            e_xy += ex * vdy;
            e_yy += ey * vdy;
          }
        }
        float* g = pair_grad + static_cast<int64_t>(rows[begin + pos]) * kG2D;
        if (!any8(any)) {
          std::fill(g, g + kG2D, 0.0f);
          continue;
        }
        // q = A dx^2 + 2 B dx dy + C dy^2 with dx = u - mx, dy = v - my; alpha = opacity gauss, gauss = exp(-q / 2).
        const double op = s.opacity, sx = hsum8(e_x), sy = hsum8(e_y);
        g[kGMx] = static_cast<float>(op * (s.ca * sx + s.cb * sy));
        g[kGMy] = static_cast<float>(op * (s.cb * sx + s.cc * sy));
        g[kGA] = static_cast<float>(-0.5 * op * hsum8(e_xx));
        g[kGB] = static_cast<float>(-op * hsum8(e_xy));
        g[kGC] = static_cast<float>(-0.5 * op * hsum8(e_yy));
        g[kGOp] = hsum8(e0);
        g[kGR] = hsum8(g_r);
        g[kGG] = hsum8(g_g);
        g[kGBl] = hsum8(g_bl);
        g[kGZ] = hsum8(g_z);
      }
    }
}

// Chain the 2D gradients through conic -> cov2d -> (J, cov_cam) and mean2d -> means_cam, in double. Walks the
// Gaussians in index order, so every read and write is sequential (culled ones get zeros); a Gaussian's 2D
// gradient is the sum of its tiles' rows, added in tile order whatever the thread count.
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
      std::fill_n(g_cov + 9 * i, 9, 0.0f);
      std::fill_n(g_colors + 3 * i, 3, 0.0f);
      g_opac[i] = 0.0f;
      continue;
    }
    double g[kG2D] = {};
    for (const float* pg = pair_grad + row0 * kG2D; pg < pair_grad + row1 * kG2D; pg += kG2D)
      for (int c = 0; c < kG2D; ++c) g[c] += pg[c];
    const float* m = means + 3 * i;
    const float* cv = cov + 9 * i;
    g_colors[3 * i] = static_cast<float>(g[kGR]);
    g_colors[3 * i + 1] = static_cast<float>(g[kGG]);
    g_colors[3 * i + 2] = static_cast<float>(g[kGBl]);
    g_opac[i] = static_cast<float>(g[kGOp]);

    const double x = m[0], y = m[1], z = m[2];
    const double iz = 1.0 / z;
    double J[2][3] = {{cam.fx * iz, 0.0, -cam.fx * x * iz * iz}, {0.0, cam.fy * iz, -cam.fy * y * iz * iz}};
    double S[3][3];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) S[r][c] = cv[3 * r + c];
    double JS[2][3] = {};
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c)
        for (int l = 0; l < 3; ++l) JS[r][c] += J[r][l] * S[l][c];
    const double a = JS[0][0] * J[0][0] + JS[0][1] * J[0][1] + JS[0][2] * J[0][2] + kLowpass;
    const double b = JS[0][0] * J[1][0] + JS[0][1] * J[1][1] + JS[0][2] * J[1][2];
    const double c = JS[1][0] * J[1][0] + JS[1][1] * J[1][1] + JS[1][2] * J[1][2] + kLowpass;
    const double det = a * c - b * b;
    const double id2 = 1.0 / (det * det);
    // conic (A, B, C) = (c, -b, a) / det; reverse mode through the inverse.
    const double gA = g[kGA], gB = g[kGB], gC = g[kGC];
    const double ga = (-c * c * gA + b * c * gB - b * b * gC) * id2;
    const double gb = (2.0 * b * c * gA - (a * c + b * b) * gB + 2.0 * a * b * gC) * id2;
    const double gc = (-b * b * gA + a * b * gB - a * a * gC) * id2;
    // dL/dcov2d as autograd sees it: only [0,0], [0,1] and [1,1] are read, so G is not symmetric.
    const double G[2][2] = {{ga, gb}, {0.0, gc}};
    // dL/dcov_cam = J^T G J (each of the 9 entries independent, like autograd of the reference).
    double GJ[2][3] = {};
    for (int r = 0; r < 2; ++r)
      for (int cc = 0; cc < 3; ++cc)
        for (int l = 0; l < 2; ++l) GJ[r][cc] += G[r][l] * J[l][cc];
    for (int r = 0; r < 3; ++r)
      for (int cc = 0; cc < 3; ++cc) {
        double acc = 0.0;
        for (int l = 0; l < 2; ++l) acc += J[l][r] * GJ[l][cc];
        g_cov[9 * i + 3 * r + cc] = static_cast<float>(acc);
      }
    // dL/dJ = G J S^T + G^T J S.
    double gJ[2][3] = {};
    for (int r = 0; r < 2; ++r)
      for (int cc = 0; cc < 3; ++cc) {
        double acc = 0.0;
        for (int l = 0; l < 2; ++l) {
          double jst = 0.0, js = 0.0;  // (J S^T)[l][cc], (J S)[l][cc]
          for (int mm = 0; mm < 3; ++mm) jst += J[l][mm] * S[cc][mm];
          js = JS[l][cc];
          acc += G[r][l] * jst + G[l][r] * js;
        }
        gJ[r][cc] = acc;
      }
    const double fx = cam.fx, fy = cam.fy;
    const double gu = g[kGMx], gv = g[kGMy];
    const double gx = gu * fx * iz - gJ[0][2] * fx * iz * iz;
    const double gy = gv * fy * iz - gJ[1][2] * fy * iz * iz;
    const double gz = g[kGZ] - gu * fx * x * iz * iz - gv * fy * y * iz * iz - gJ[0][0] * fx * iz * iz +
                      gJ[0][2] * 2.0 * fx * x * iz * iz * iz - gJ[1][1] * fy * iz * iz +
                      gJ[1][2] * 2.0 * fy * y * iz * iz * iz;
    g_means[3 * i] = static_cast<float>(gx);
    g_means[3 * i + 1] = static_cast<float>(gy);
    g_means[3 * i + 2] = static_cast<float>(gz);
  }
}

void composite_backward(const ForwardState& st, const float* g_color, const float* g_depth, const float* g_sil,
                        const float* means, const float* cov, float* g_means, float* g_cov, float* g_colors,
                        float* g_opac) {
  const int ntiles = st.cam.tiles_x() * st.cam.tiles_y();
  // One row of 2D gradients per Gaussian-tile pair, each written by the one thread that owns the tile: no
  // per-thread copies to zero and reduce, and the same memory whatever the thread count.
  std::unique_ptr<float[]> pair_grad(new float[static_cast<size_t>(st.num_pairs()) * kG2D]);
#pragma omp parallel num_threads(st.num_threads)
  {
#pragma omp for schedule(dynamic, 1)
    for (int t = 0; t < ntiles; ++t) backward_tile(st, t, g_color, g_depth, g_sil, pair_grad.get());
    // Implicit barrier of omp for: every slot is written.
    chain_projection(st, pair_grad.get(), means, cov, g_means, g_cov, g_colors, g_opac);
  }
}

Camera make_camera(double fx, double fy, double cx, double cy, int width, int height) {
  if (width <= 0 || height <= 0)
    throw std::invalid_argument("image size must be positive, got " + std::to_string(width) + "x" +
                                std::to_string(height));
  if (!(std::isfinite(fx) && std::isfinite(fy) && fx > 0 && fy > 0 && std::isfinite(cx) && std::isfinite(cy)))
    throw std::invalid_argument("intrinsics must be finite with fx, fy > 0");
  return Camera{fx, fy, cx, cy, width, height};
}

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
  farray out_color({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width), py::ssize_t{3}});
  farray out_depth({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)});
  farray out_sil({static_cast<py::ssize_t>(height), static_cast<py::ssize_t>(width)});
  std::shared_ptr<ForwardState> st;
  {
    py::gil_scoped_release nogil;
    st = preprocess_and_bin(cam, n, means.data(), cov.data(), colors.data(), opac.data(), threads);
    const auto t0 = std::chrono::steady_clock::now();
    composite_forward(*st, out_color.mutable_data(), out_depth.mutable_data(), out_sil.mutable_data());
    st->ms_composite = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return py::make_tuple(out_color, out_depth, out_sil, st);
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

}  // namespace

PYBIND11_MODULE(_raster_native_ext, mod) {
  mod.doc() = "Native CPU Gaussian rasterizer (OpenMP over 16x16 tiles); see mapper/slam/_raster_native.py";
  mod.attr("TILE_PX") = kTile;
  py::class_<ForwardState, std::shared_ptr<ForwardState>>(mod, "ForwardState")
      .def_property_readonly("num_visible", [](const ForwardState& s) { return s.splats.size(); })
      .def_property_readonly("num_pairs", &ForwardState::num_pairs)
      .def_readonly("num_threads", &ForwardState::num_threads)
      .def_property_readonly("timings_ms", [](const ForwardState& s) {
        py::dict d;
        d["project"] = s.ms_project;
        d["sort_bin"] = s.ms_sort_bin;
        d["composite"] = s.ms_composite;
        return d;
      });
  mod.def("forward", &forward, py::arg("means_cam"), py::arg("cov_cam"), py::arg("colors"), py::arg("opacities"),
          py::arg("fx"), py::arg("fy"), py::arg("cx"), py::arg("cy"), py::arg("width"), py::arg("height"),
          py::arg("num_threads") = 0,
          "Render. Returns (color (H, W, 3), depth (H, W), silhouette (H, W), state for backward); float32.");
  mod.def("backward", &backward, py::arg("state"), py::arg("grad_color"), py::arg("grad_depth"),
          py::arg("grad_silhouette"), py::arg("means_cam"), py::arg("cov_cam"),
          "Gradients (means_cam (N, 3), cov_cam (N, 3, 3), colors (N, 3), opacities (N,)) of the forward in state.");
  mod.def("max_threads", []() { return omp_get_max_threads(); });
}
