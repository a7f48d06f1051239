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

#include <atomic>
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

namespace generic {
#include "ssim_kernels.inc"
}  // namespace generic
#pragma GCC push_options
#pragma GCC target("avx2")
namespace avx2 {
#include "ssim_kernels.inc"
}  // namespace avx2
#pragma GCC pop_options

bool cpu_has_avx2() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
}
std::atomic<bool> g_avx2{cpu_has_avx2()};  // changed only by set_isa (tests)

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
    const bool wide = g_avx2.load();
    const auto blur = wide ? avx2::blur_planes : generic::blur_planes;
    blur(stack.data(), blurred.data(), 3 * c, h, w, row, tmp);
    const float *mux = blurred.data(), *exx = mux + n, *exy = exx + n;
    // Reused for the three gradient maps (d mu, d sigma_xx, d sigma_xy) when want_grad.
    float *dmu = stack.data(), *dxx = dmu + n, *dxy = dxx + n;
    const float k = 1.0f / static_cast<float>(n);
    float* ps = smap.data();
    // The SSIM terms first, their sum after: a float sum inside would keep the compiler from vectorising.
    if (want_grad)
      (wide ? avx2::ssim_terms_and_grads : generic::ssim_terms_and_grads)(n, mux, exx, exy, pmy, peyy, k, ps, dmu,
                                                                         dxx, dxy);
    else
      (wide ? avx2::ssim_terms : generic::ssim_terms)(n, mux, exx, exy, pmy, peyy, ps);
    for (size_t i = 0; i < n; ++i) total += ps[i];   // in double: the mean of ~1e5 terms keeps float's precision
    if (want_grad) {
      // The zero-padded blur with a symmetric window is its own adjoint: blur the three maps back.
      blur(stack.data(), blurred.data(), 3 * c, h, w, row, tmp);
      const float *bmu = blurred.data(), *bxx = bmu + n, *bxy = bxx + n;
      float* pg = grad.mutable_data();
      for (size_t i = 0; i < n; ++i) pg[i] = bmu[i] + 2.0f * px[i] * bxx[i] + py_[i] * bxy[i];
    }
  }
  return py::make_tuple(total / static_cast<double>(n), grad);
}

// The target's half, once per view and mapping round: blurred mean and second moment of y (C, H, W).
py::tuple target_moments(const farray& y) {
  if (y.ndim() != 3 || y.shape(0) <= 0 || y.shape(1) <= 0 || y.shape(2) <= 0)
    throw std::invalid_argument("y must be a non-empty (C, H, W) float32 image");
  const int c = static_cast<int>(y.shape(0)), h = static_cast<int>(y.shape(1)), w = static_cast<int>(y.shape(2));
  const size_t n = static_cast<size_t>(c) * h * w;
  farray moments({2 * c, h, w});
  {
    py::gil_scoped_release nogil;
    thread_local std::vector<float> stack, row, tmp;
    stack.resize(2 * n);
    const float* py_ = y.data();
    for (size_t i = 0; i < n; ++i) {
      stack[i] = py_[i];
      stack[n + i] = py_[i] * py_[i];
    }
    (g_avx2.load() ? avx2::blur_planes : generic::blur_planes)(stack.data(), moments.mutable_data(), 2 * c, h, w,
                                                                row, tmp);
  }
  return py::make_tuple(moments[py::slice(0, c, 1)], moments[py::slice(c, 2 * c, 1)]);
}

}  // namespace

PYBIND11_MODULE(_ssim_native_ext, mod) {
  mod.doc() = "Native SSIM against a fixed target (value + gradient); see mapper/slam/_metrics.py";
  mod.def("ssim_to_target", &ssim_to_target, py::arg("x"), py::arg("y"), py::arg("mu_y"), py::arg("eyy"),
          py::arg("want_grad"), "(mean SSIM, d mean SSIM / dx or empty); all (C, H, W) float32.");
  mod.def("target_moments", &target_moments, py::arg("y"),
          "(blurred mean, blurred second moment), each (C, H, W), of y (C, H, W) float32.");
  mod.def("isa", []() { return std::string(g_avx2.load() ? "avx2" : "generic"); },
          "Which compiled copy of the kernels runs: 'avx2' or 'generic' (SSE2).");
  mod.def(
      "set_isa",
      [](const std::string& name) {
        if (name == "generic") {
          g_avx2 = false;
        } else if (name == "avx2" || name == "auto") {
          if (name == "avx2" && !cpu_has_avx2()) throw std::invalid_argument("this CPU has no AVX2");
          g_avx2 = cpu_has_avx2();
        } else {
          throw std::invalid_argument("isa must be 'auto', 'avx2' or 'generic', got '" + name + "'");
        }
      },
      py::arg("name"), "Pick the kernels for later calls (for tests comparing the two copies).");
}
