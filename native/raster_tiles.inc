// Per-tile compositing kernels of native/raster.cpp, included there twice: once plain (8-lane vectors as SSE
// pairs, no FMA) and once under `#pragma GCC target("avx2,fma")` with GOSLAM_AVX2 defined. Each copy lives in its
// own namespace with its own force-inlined helpers, so no vector ever crosses between the two targets.
//
// Forward and backward of one render always run the same copy (ForwardState::isa), and both evaluate alpha
// through the one eval_alpha8 below, so they take bit-identical decisions (draw, stop) whichever copy runs.
// -ffp-contract=off keeps the compiler from fusing anything on its own; the AVX2 copy fuses only where fma8 says.

// Every helper taking or returning a vector is force-inlined: an out-of-line call would pass 32-byte vectors under
// the ABI of whichever target compiled the callee (what -Wpsabi warns about).
#define VINLINE inline __attribute__((always_inline))

// Broadcast through a shuffle: GCC turns it into one vbroadcastss, where the 8-element initialiser became a chain
// of vinsertps rebuilt on every use.
VINLINE v8f splat8(float x) { return __builtin_shuffle(v8f{x}, v8i{}); }
VINLINE v8i splat8i(int32_t x) { return __builtin_shuffle(v8i{x}, v8i{}); }
VINLINE v8f select8(v8i m, v8f a, v8f b) { return m ? a : b; }
VINLINE float hsum8(v8f v) {  // shuffle tree: 3 adds instead of 8 lane extractions
  v += __builtin_shuffle(v, v8i{4, 5, 6, 7, 0, 1, 2, 3});
  v += __builtin_shuffle(v, v8i{2, 3, 0, 1, 6, 7, 4, 5});
  v += __builtin_shuffle(v, v8i{1, 0, 3, 2, 5, 4, 7, 6});
  return v[0];
}
// a where m, else +0: one AND instead of a blend (two micro-ops on most x86 cores).
VINLINE v8f keep8(v8i m, v8f a) { return (v8f)((v8i)a & m); }
#ifdef GOSLAM_AVX2
VINLINE v8f fma8(v8f a, v8f b, v8f c) { return (v8f)_mm256_fmadd_ps((__m256)a, (__m256)b, (__m256)c); }
VINLINE bool any8(v8i m) { return !_mm256_testz_si256((__m256i)m, (__m256i)m); }
// One vmaxps / vminps where the comparison-and-select spelling becomes compare + blend. They differ only for a NaN
// x (which then gives c, not NaN); no lane the kernels keep is NaN.
VINLINE v8f max8(v8f x, v8f c) { return (v8f)_mm256_max_ps((__m256)x, (__m256)c); }
VINLINE v8f min8(v8f x, v8f c) { return (v8f)_mm256_min_ps((__m256)x, (__m256)c); }
#else
VINLINE v8f fma8(v8f a, v8f b, v8f c) { return a * b + c; }
VINLINE v8f max8(v8f x, v8f c) { return x < c ? c : x; }
VINLINE v8f min8(v8f x, v8f c) { return x > c ? c : x; }
VINLINE bool any8(v8i m) {
  const v4l x = (v4l)m;
  return (x[0] | x[1] | x[2] | x[3]) != 0;
}
#endif

// exp for x in [-87.3, 88.3] (clamped), about 1 ulp: Cody-Waite range reduction + the Cephes expf polynomial,
// evaluated by Estrin's scheme (half the dependent steps of Horner's; the loops are latency bound). Our own so
// forward and backward agree bit for bit; glibc's may vectorise differently.
VINLINE v8f exp8(v8f x) {
  x = min8(max8(x, splat8(-87.3f)), splat8(88.3f));
  const v8f magic = splat8(12582912.0f);  // 1.5 * 2^23: adding it rounds to an integer in the low mantissa bits
  const v8f t = fma8(x, splat8(1.44269504088896341f), magic);
  const v8f n = t - magic;
  const v8i ni = (v8i)t - (v8i)magic;
  const v8f r = fma8(n, splat8(2.12194440e-4f), fma8(n, splat8(-0.693359375f), x));
  const v8f r2 = r * r, r4 = r2 * r2;
  const v8f p01 = fma8(splat8(1.9875691500e-4f), r, splat8(1.3981999507e-3f));
  const v8f p23 = fma8(splat8(8.3334519073e-3f), r, splat8(4.1665795894e-2f));
  const v8f p45 = fma8(splat8(1.6666665459e-1f), r, splat8(5.0000001201e-1f));
  const v8f y = fma8(fma8(r4, p01, fma8(r2, p23, p45)), r2, r + splat8(1.0f));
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
  v8f mx, ca, cb2, op, qcut;
  v8i npd;    // all ones when not positive definite: alpha is then tested against 1/255 too
  v8f ratio;  // exp(-C): the second difference of -q/2 down the rows is -C
  float my, cc;
  bool walk;
};
VINLINE SplatV broadcast(const Splat& s) {
  SplatV v{splat8(s.mx), splat8(s.ca), splat8(2.0f * s.cb), splat8(s.opacity), splat8(s.qcut),
           splat8i(s.pd ? 0 : -1), splat8(1.0f), s.my, s.cc, s.walk != 0};
  if (v.walk) v.ratio = exp8(splat8(-s.cc));
  return v;
}
// q = A dx^2 + 2 B dx dy + C dy^2 = dx (A dx + 2 B dy) + C dy^2
VINLINE v8f q8(const SplatV& s, v8f dx, float dy) {
  return fma8(dx, fma8(s.ca, dx, s.cb2 * splat8(dy)), splat8(s.cc * dy * dy));
}
// exp(-q/2) down one column of 8 pixels, row after row: with dq(v) = q(v + 1) - q(v) = 2 B dx + C (2 dy + 1),
// g(v + 1) = g(v) r(v) and r(v + 1) = r(v) exp(-C), so each row costs two products instead of an exp (about a
// fifth of a row's instructions). Relative error after n rows ~ n^2 / 2 float roundings (< 1e-5 over a 16-row
// tile); the draw decisions do not use it (q <= qcut, q computed directly). Forward and backward step the same
// columns through the same rows in the same order, so they see the same values bit for bit.
struct RowWalk {
  v8f g, r;
};
VINLINE RowWalk walk_start(const SplatV& s, v8f dx, float dy0) {
  return RowWalk{exp8(splat8(-0.5f) * q8(s, dx, dy0)),
                 exp8(splat8(-0.5f) * fma8(s.cb2, dx, splat8(s.cc * (2.0f * dy0 + 1.0f))))};
}
// This row's exp(-q/2) from the walk, which moves on to the next row; called on every row, skipped or not.
VINLINE v8f walk_step(const SplatV& s, RowWalk& w) {
  const v8f g = w.g;
  if (s.walk) {
    w.g = g * w.r;
    w.r = w.r * s.ratio;
  }
  return g;
}
VINLINE v8f row_gauss(const SplatV& s, v8f walked, v8f q) { return s.walk ? walked : exp8(splat8(-0.5f) * q); }
VINLINE Alpha8 eval_alpha8(const SplatV& s, v8f dx, v8f q, v8f gauss) {
  Alpha8 a;
  a.dx = dx;
  a.q = q;
  a.gauss = gauss;
  a.alpha = min8(s.op * gauss, splat8(kMaxAlpha));
  a.ok = (q <= s.qcut) & ((a.alpha >= splat8(kMinAlpha)) | ~s.npd);
  return a;
}

VINLINE v8f lane_index() { return v8f{0, 1, 2, 3, 4, 5, 6, 7}; }

// Inside a tile the loop is Gaussian-outer, pixel-inner over (the splat's box intersect the tile), in chunks of 8
// pixels of one row starting at the box's left edge (a box up to 8 px wide is one chunk per row, not two).
void forward_tile(ForwardState& st, int t, float* out_color, float* out_depth, float* out_sil) {
  const Camera& cam = st.cam;
  const int W = cam.width, H = cam.height, tx = cam.tiles_x();
  const Splat* splats = st.splats.data();
  const int32_t* pairs = st.pairs.data();
  const int px0 = (t % tx) * kTileW, py0 = (t / tx) * kTileH;
  const int pw = std::min(kTileW, W - px0), ph = std::min(kTileH, H - py0);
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
  const v8f lanes = lane_index();
  const int64_t begin = st.tile_offsets[t], end = st.tile_offsets[t + 1];
  for (int64_t k = begin; k < end && active > 0; ++k) {
    const Splat s = splats[pairs[k]];
    const SplatV sv = broadcast(s);
    const v8i vpos = splat8i(static_cast<int32_t>(k - begin));
    const int u0 = std::max(s.u0, px0), u1 = std::min(s.u1, px0 + pw - 1);
    const int v0 = std::max(s.v0, py0), v1 = std::min(s.v1, py0 + ph - 1);
    const v8f c_r = splat8(s.r), c_g = splat8(s.g), c_b = splat8(s.b), c_z = splat8(s.z);
    for (int c0 = u0 - px0; c0 <= u1 - px0; c0 += 8) {
      const v8f u = splat8(static_cast<float>(px0 + c0)) + lanes;
      const v8i inspan = (u >= splat8(static_cast<float>(u0))) & (u <= splat8(static_cast<float>(u1)));
      const v8f dx = u - sv.mx;
      RowWalk walk{};
      if (sv.walk) walk = walk_start(sv, dx, static_cast<float>(v0) - s.my);
      for (int v = v0; v <= v1; ++v) {
        const int p = (v - py0) * kTileW + c0;
        const v8f walked = walk_step(sv, walk);  // steps the walk even when the row is skipped
        v8i& dn = *reinterpret_cast<v8i*>(done + p);
        const v8i live = inspan & ~dn;
        if (!any8(live)) continue;
        const float dy = static_cast<float>(v) - s.my;
        const v8f q = q8(sv, dx, dy);
        const Alpha8 a = eval_alpha8(sv, dx, q, row_gauss(sv, walked, q));
        v8f& vt = *reinterpret_cast<v8f*>(T + p);
        const v8f tn = vt * (splat8(1.0f) - a.alpha);
        v8i draw = live & a.ok;
        const v8i stop = draw & (tn < splat8(kMinT));  // stop before this Gaussian, for good
        if (any8(stop)) {  // rare: once per pixel
          dn |= stop;
          for (int l = 0; l < 8; ++l) active += stop[l];  // stop lanes are -1
          draw &= ~stop;
        }
        const v8f w = keep8(draw, a.alpha * vt);
        v8f& vr = *reinterpret_cast<v8f*>(cr + p);
        v8f& vg = *reinterpret_cast<v8f*>(cg + p);
        v8f& vb = *reinterpret_cast<v8f*>(cb + p);
        v8f& vd = *reinterpret_cast<v8f*>(cd + p);
        v8f& vs = *reinterpret_cast<v8f*>(cs + p);
        vr = fma8(w, c_r, vr);
        vg = fma8(w, c_g, vg);
        vb = fma8(w, c_b, vb);
        vd = fma8(w, c_z, vd);
        vs += w;
        vt = select8(draw, tn, vt);
        v8i& vl = *reinterpret_cast<v8i*>(last + p);
        vl = draw ? vpos : vl;
      }
    }
  }
  for (int v = 0; v < ph; ++v)
    for (int u = 0; u < pw; ++u) {
      const int p = v * kTileW + u;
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

// Back to front over the tile list, as 3DGS does. One row of 2D gradients per (tile, splat) pair, summed over the
// splat's pixels in registers and written once to the pair's row (no races, no atomics).
void backward_tile(const ForwardState& st, int t, const float* g_color, const float* g_depth, const float* g_sil,
                   float* pair_grad) {
  const Camera& cam = st.cam;
  const int W = cam.width, H = cam.height, tx = cam.tiles_x();
  const Splat* splats = st.splats.data();
  const int32_t* pairs = st.pairs.data();
  const int px0 = (t % tx) * kTileW, py0 = (t / tx) * kTileH;
  const int pw = std::min(kTileW, W - px0), ph = std::min(kTileH, H - py0);
  // Per pixel: transmittance after the Gaussian being visited (recovered back to front by dividing by
  // 1 - alpha), and acc = sum over later contributions of w_j (c_j . gC + z_j gD + gS).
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
      const int p = v * kTileW + u;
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
  // Every row of the tile is written: behind every pixel's last contribution a splat has no gradient here.
  for (int64_t k = begin + max_last + 1; k < end; ++k) std::fill_n(pair_grad + k * kG2D, kG2D, 0.0f);
  const v8f zero = splat8(0.0f), one = splat8(1.0f), lanes = lane_index();
  for (int pos = max_last; pos >= 0; --pos) {
    const Splat s = splats[pairs[begin + pos]];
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
      const v8f u = splat8(static_cast<float>(px0 + c0)) + lanes;
      const v8i inspan = (u >= splat8(static_cast<float>(u0))) & (u <= splat8(static_cast<float>(u1)));
      const v8f dx = u - sv.mx;
      RowWalk walk{};
      if (sv.walk) walk = walk_start(sv, dx, static_cast<float>(v0) - s.my);
      for (int v = v0; v <= v1; ++v) {
        const int p = (v - py0) * kTileW + c0;
        const v8f walked = walk_step(sv, walk);  // the forward's value: same walk, same steps
        const v8i& vl = *reinterpret_cast<const v8i*>(last + p);
        // Contributed in the forward: before (or at) this pixel's last contribution and drawn.
        const v8i cand = inspan & (vpos <= vl);
        if (!any8(cand)) continue;
        const float dy = static_cast<float>(v) - s.my;
        const v8f q = q8(sv, dx, dy);
        const Alpha8 a = eval_alpha8(sv, dx, q, row_gauss(sv, walked, q));
        const v8i m = cand & a.ok;
        any |= m;
        v8f& vt = *reinterpret_cast<v8f*>(T + p);
        v8f& va = *reinterpret_cast<v8f*>(acc + p);
        const v8f pgr = *reinterpret_cast<const v8f*>(gr + p), pgg = *reinterpret_cast<const v8f*>(gg + p);
        const v8f pgb = *reinterpret_cast<const v8f*>(gb + p), pgd = *reinterpret_cast<const v8f*>(gd + p);
        const v8f pgs = *reinterpret_cast<const v8f*>(gs + p);
        const v8f inv_oma = one / (one - a.alpha);  // alpha <= 0.99, so at most 100
        const v8f t_before = vt * inv_oma;
        const v8f w = keep8(m, a.alpha * t_before);
        const v8f f = fma8(c_r, pgr, fma8(c_g, pgg, fma8(c_b, pgb, fma8(c_z, pgd, pgs))));
        const v8f d_alpha = t_before * f - va * inv_oma;
        va = fma8(w, f, va);  // w = +0 off m, so va is unchanged there (f is finite)
        vt = select8(m, t_before, vt);
        g_r = fma8(w, pgr, g_r);
        g_g = fma8(w, pgg, g_g);
        g_bl = fma8(w, pgb, g_bl);
        g_z = fma8(w, pgd, g_z);
        // A clamped alpha carries no gradient (torch.clamp).
        const v8f e = keep8(m & (sv.op * a.gauss < splat8(kMaxAlpha)), d_alpha * a.gauss);
        const v8f vdy = splat8(dy);
        const v8f ex = e * a.dx, ey = e * vdy;
        e0 += e;
        e_x += ex;
        e_y += ey;
        e_xx = fma8(ex, a.dx, e_xx);
        e_xy = fma8(ex, vdy, e_xy);
        e_yy = fma8(ey, vdy, e_yy);
      }
    }
    float* g = pair_grad + (begin + pos) * kG2D;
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

#undef VINLINE
