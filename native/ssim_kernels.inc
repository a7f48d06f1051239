// The per-pixel kernels of native/ssim.cpp, included there twice: plain (SSE2) and under
// `#pragma GCC target("avx2")`, each copy in its own namespace. No FMA anywhere (-ffp-contract=off, and no fma
// target), and every output is the same sequence of IEEE adds, multiplies and divides in both: the two copies give
// bit-identical results (tests/mapper/test_slam.py compares them).

// Blur `planes` planes of h x w from `in` into `out` (both planes * h * w floats; may not alias), zero padded.
// `row` (w + 2 kHalf) and `tmp` (h * w) are scratch. Each output is one register sum over the 11 taps (the tap
// loop unrolls, the pixel loop vectorises).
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

void ssim_terms(size_t n, const float* __restrict mux, const float* __restrict exx, const float* __restrict exy,
                const float* __restrict pmy, const float* __restrict peyy, float* __restrict ps) {
  for (size_t i = 0; i < n; ++i) {
    const float mx = mux[i], my = pmy[i];
    const float mxy = mx * my;
    const float d2 = (exx[i] - mx * mx) + (peyy[i] - my * my) + kC2;
    ps[i] = (2.0f * mxy + kC1) * (2.0f * (exy[i] - mxy) + kC2) / ((mx * mx + my * my + kC1) * d2);
  }
}

