// Native SSIM of a render against a fixed target, value and gradient in one pass (issue 21), the fast twin of
// mapper/slam/_metrics.py::_SsimToTarget (torch) and ssim_band_reference (autograd): the same function, 11 x 11
// Gaussian window (sigma 1.5) as a separable zero-padded blur, C1 = 0.01^2, C2 = 0.03^2, mean over 3 H W.
//
// Why: at 160x120 the torch twin's banded matrix products plus ~30 elementwise temporaries were 5 ms of a ~21 ms
// mapping step (bench/RESULTS.md bench_map_step); here each plane is blurred row by row out of padded buffers that
// stay in cache, and the per-pixel SSIM terms are fused into one loop.
//
// Layout: planar float32, (3, H, W) C-contiguous. The blur is rows first (along W), then columns (along H), each
// tap sum in the window's order; the torch twin sums in matmul order, so results agree to float rounding.
// Single-threaded (the mapping step runs beside tracking on the other core); the loops are written for the
// compiler's vectoriser (contiguous, no aliasing).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace py = pybind11;

namespace {

constexpr int kTaps = 11;
constexpr int kHalf = kTaps / 2;
constexpr float kC1 = 0.01f * 0.01f;
constexpr float kC2 = 0.03f * 0.03f;

using farray = py::array_t<float, py::array::c_style | py::array::forcecast>;

struct Window {
  float g[kTaps];
  Window() {
    // The torch twin's _gauss_1d: computed in double, normalised, then cast.
    double w[kTaps], sum = 0.0;
    for (int k = 0; k < kTaps; ++k) {
      const double x = k - kHalf;
      w[k] = std::exp(-(x * x) / (2.0 * 1.5 * 1.5));
      sum += w[k];
    }
    for (int k = 0; k < kTaps; ++k) g[k] = static_cast<float>(w[k] / sum);
  }
};
const Window kWindow;

// Blur `planes` planes of h x w from `in` into `out` (both planes * h * w floats; may not alias), zero padded.
// `row` (w + 2 kHalf) and `tmp` (h * w) are scratch. Each output is one register sum over the 11 taps (the tap
// loop unrolls, the pixel loop vectorises); no FMA is allowed (-ffp-contract=off), so the AVX2 clone rounds
// exactly as the SSE2 one does.
__attribute__((target_clones("avx2", "default")))
void blur_planes(const float* __restrict in, float* __restrict out, int planes, int h, int w,
                 std::vector<float>& row, std::vector<float>& tmp) {
  const float* g = kWindow.g;
  const size_t hw = static_cast<size_t>(h) * w;
  row.assign(static_cast<size_t>(w) + 2 * kHalf, 0.0f);
  tmp.resize(hw);
  for (int p = 0; p < planes; ++p) {
    const float* src = in + p * hw;
    float* __restrict t = tmp.data();
    // rows: t[v, u] = sum_k g[k] src[v, u + k - kHalf]
    for (int v = 0; v < h; ++v) {
      float* __restrict r = row.data();
      const float* s = src + static_cast<size_t>(v) * w;
      for (int u = 0; u < w; ++u) r[kHalf + u] = s[u];
      float* __restrict o = t + static_cast<size_t>(v) * w;
      for (int u = 0; u < w; ++u) {
        float acc = g[0] * r[u];
        for (int k = 1; k < kTaps; ++k) acc += g[k] * r[u + k];
        o[u] = acc;
      }
    }
    // columns: out[v, u] = sum_k g[k] t[v + k - kHalf, u], rows outside the image are zero (skipped)
    float* dst = out + p * hw;
    for (int v = 0; v < h; ++v) {
      float* __restrict o = dst + static_cast<size_t>(v) * w;
      if (v >= kHalf && v + kHalf < h) {
        const float* t0 = t + static_cast<size_t>(v - kHalf) * w;
        for (int u = 0; u < w; ++u) {
          float acc = g[0] * t0[u];
          for (int k = 1; k < kTaps; ++k) acc += g[k] * t0[static_cast<size_t>(k) * w + u];
          o[u] = acc;
        }
        continue;
      }
      for (int u = 0; u < w; ++u) o[u] = 0.0f;     // near the top / bottom edge: the taps inside the image
      for (int k = 0; k < kTaps; ++k) {
        const int vv = v + k - kHalf;
        if (vv < 0 || vv >= h) continue;
        const float gk = g[k];
        const float* tk = t + static_cast<size_t>(vv) * w;
        for (int u = 0; u < w; ++u) o[u] += gk * tk[u];
      }
    }
  }
}

// Per pixel: the SSIM term s and, for the gradient, d s / d mu_x, d s / d sigma_xx, d s / d sigma_xy (times k =
// 1 / count, the mean's weight). Own functions with restrict pointers, so the loops vectorise (inline, with the
// scratch vectors in view, GCC kept them scalar: ~2 ms of a 320x240 call).
__attribute__((target_clones("avx2", "default")))
void ssim_terms_and_grads(size_t n, const float* __restrict mux, const float* __restrict exx,
                          const float* __restrict exy, const float* __restrict pmy, const float* __restrict peyy,
                          float k, float* __restrict ps, float* __restrict dmu, float* __restrict dxx,
                          float* __restrict dxy) {
  for (size_t i = 0; i < n; ++i) {
    const float mx = mux[i], my = pmy[i];
    const float mxy = mx * my;
    const float a1 = 2.0f * mxy + kC1, a2 = 2.0f * (exy[i] - mxy) + kC2;
    const float d1 = mx * mx + my * my + kC1;
    const float d2 = (exx[i] - mx * mx) + (peyy[i] - my * my) + kC2;
    const float inv = 1.0f / (d1 * d2);
    const float s = a1 * a2 * inv;
    ps[i] = s;
    const float g_sxy = 2.0f * k * a1 * inv;
    const float g_sxx = -k * s / d2;
    dxy[i] = g_sxy;
    dxx[i] = g_sxx;
    dmu[i] = 2.0f * k * my * a2 * inv - 2.0f * k * s * mx / d1 - 2.0f * mx * g_sxx - my * g_sxy;
  }
}

__attribute__((target_clones("avx2", "default")))
void ssim_terms(size_t n, const float* __restrict mux, const float* __restrict exx, const float* __restrict exy,
                const float* __restrict pmy, const float* __restrict peyy, float* __restrict ps) {
  for (size_t i = 0; i < n; ++i) {
    const float mx = mux[i], my = pmy[i];
    const float mxy = mx * my;
    const float d2 = (exx[i] - mx * mx) + (peyy[i] - my * my) + kC2;
    ps[i] = (2.0f * mxy + kC1) * (2.0f * (exy[i] - mxy) + kC2) / ((mx * mx + my * my + kC1) * d2);
  }
}

void check(const farray& a, int c, int h, int w, const char* name) {
  if (a.ndim() != 3 || a.shape(0) != c || a.shape(1) != h || a.shape(2) != w)
    throw std::invalid_argument(std::string(name) + " must be (" + std::to_string(c) + ", " + std::to_string(h) +
                                ", " + std::to_string(w) + ") float32");
}

// Mean SSIM of x against y (both (C, H, W)) given the target's blurred mean mu_y and second moment eyy (C, H, W);
// with want_grad, also d(mean SSIM)/dx (C, H, W), else an empty array.
py::tuple ssim_to_target(const farray& x, const farray& y, const farray& mu_y, const farray& eyy, bool want_grad) {
  if (x.ndim() != 3) throw std::invalid_argument("x must be (C, H, W) float32");
  const int c = static_cast<int>(x.shape(0)), h = static_cast<int>(x.shape(1)), w = static_cast<int>(x.shape(2));
  if (c <= 0 || h <= 0 || w <= 0) throw std::invalid_argument("x must be a non-empty (C, H, W) image");
  check(y, c, h, w, "y");
  check(mu_y, c, h, w, "mu_y");
  check(eyy, c, h, w, "eyy");
  const size_t n = static_cast<size_t>(c) * h * w;
  farray grad = want_grad ? farray({c, h, w}) : farray({0, 0, 0});
  double total = 0.0;
  {
    py::gil_scoped_release nogil;
    const float *px = x.data(), *py_ = y.data(), *pmy = mu_y.data(), *peyy = eyy.data();
    // Scratch kept per thread between calls: freeing a few MB each call (320x240) handed them back to the OS and
    // the next call page-faulted them in again, ~1300 faults a call.
    thread_local std::vector<float> stack, blurred, row, tmp, smap;
    stack.resize(3 * n);
    blurred.resize(3 * n);
    smap.resize(n);
    float *sx = stack.data(), *sxx = sx + n, *sxy = sxx + n;
    for (size_t i = 0; i < n; ++i) {
      sx[i] = px[i];
      sxx[i] = px[i] * px[i];
      sxy[i] = px[i] * py_[i];
    }
    blur_planes(stack.data(), blurred.data(), 3 * c, h, w, row, tmp);
    const float *mux = blurred.data(), *exx = mux + n, *exy = exx + n;
    // Reused for the three gradient maps (d mu, d sigma_xx, d sigma_xy) when want_grad.
    float *dmu = stack.data(), *dxx = dmu + n, *dxy = dxx + n;
    const float k = 1.0f / static_cast<float>(n);
    float* ps = smap.data();
    // The SSIM terms first, their sum after: a float sum inside would keep the compiler from vectorising.
    if (want_grad)
      ssim_terms_and_grads(n, mux, exx, exy, pmy, peyy, k, ps, dmu, dxx, dxy);
    else
      ssim_terms(n, mux, exx, exy, pmy, peyy, ps);
    for (size_t i = 0; i < n; ++i) total += ps[i];   // in double: the mean of ~1e5 terms keeps float's precision
    if (want_grad) {
      // The zero-padded blur with a symmetric window is its own adjoint: blur the three maps back.
      blur_planes(stack.data(), blurred.data(), 3 * c, h, w, row, tmp);
      const float *bmu = blurred.data(), *bxx = bmu + n, *bxy = bxx + n;
      float* pg = grad.mutable_data();
      for (size_t i = 0; i < n; ++i) pg[i] = bmu[i] + 2.0f * px[i] * bxx[i] + py_[i] * bxy[i];
    }
  }
  return py::make_tuple(total / static_cast<double>(n), grad);
}

}  // namespace

PYBIND11_MODULE(_ssim_native_ext, mod) {
  mod.doc() = "Native SSIM against a fixed target (value + gradient); see mapper/slam/_metrics.py";
  mod.def("ssim_to_target", &ssim_to_target, py::arg("x"), py::arg("y"), py::arg("mu_y"), py::arg("eyy"),
          py::arg("want_grad"), "(mean SSIM, d mean SSIM / dx or empty); all (C, H, W) float32.");
}
