#pragma once
// The batched Hertz-Mindlin kernel written with explicit SIMD (xsimd, Debian libxsimd-dev),
// one template for every instruction set; hertz_mindlin_avx2.cpp and hertz_mindlin_avx512.cpp
// instantiate it, each built with its own -m flags, and hertz_mindlin.cpp picks one at run
// time (hertz_mindlin.hpp, HmTarget). Model and sources: hertz_mindlin.cpp; arithmetic: the
// reference batch loop there (hm_batch_body) and the scalar law (hertz_mindlin_kernel).
// Same bits as the scalar law: every lane performs the scalar code's IEEE operations in its
// order (+, -, *, /, sqrt and |x| are exactly rounded in SIMD as in scalar code; the kernel
// calls no transcendental function), no fused multiply-add (the files build with
// -ffp-contract=off and the kernel calls no fma), and the scalar code's branches become
// selects of values computed for all lanes. Tested bit for bit (test_contact_kernels.cpp).
// Why xsimd rather than Highway (Debian libhwy-dev 1.0.3, whose HWY_DYNAMIC_DISPATCH does work
// from Debian's package): Highway's dispatch needs libhwy.so, and its load-time initialiser
// runs an instruction valgrind 3.19 cannot execute (SIGILL before main), so no binary linked
// with it could be profiled with callgrind, the repeatable measure on a shared machine;
// xsimd is header-only. Its own CPU test does not check that the operating system saves the
// vector registers, so hertz_mindlin.cpp dispatches with GCC's __builtin_cpu_supports.
// The batch arrays are 64-byte aligned and kCap long (a multiple of 8 lanes): the last
// vector of a batch of n contacts reads and writes lanes n.. kCap-1 of the batch's own
// arrays, whose results nobody reads.
#include <xsimd/xsimd.hpp>

#include "sim/dem/contact/contact_batch.hpp"

namespace pdrig::sim::dem {

template <class Arch, bool kRolling>
void hm_batch_simd_body(ContactBatch& b, double dt_s) {
  using V = xsimd::batch<double, Arch>;
  constexpr int kLanes = static_cast<int>(V::size);
  static_assert(ContactBatch::kCap % kLanes == 0);
  const V dt(dt_s), zero(0.0), half(0.5), k_damp(-1.8257418583505538);  // -2 sqrt(5/6)
  const V one(1.0), two(2.0), eight(8.0), two_thirds(2.0 / 3.0), four_15ths(4.0 / 15.0);
  const int n = b.n;
  for (int k = 0; k < n; k += kLanes) {
    auto in = [k](const double* a) { return V::load_aligned(a + k); };
    auto out = [k](double* a, const V& v) { v.store_aligned(a + k); };
    // Geometry as ContactLaw::evaluate_batch derives it.
    const V dist = xsimd::sqrt(in(b.dist2));
    const V inv_dist = one / dist;
    const V nx = inv_dist * in(b.dx), ny = inv_dist * in(b.dy), nz = inv_dist * in(b.dz);
    const V ri = in(b.ri), rj = in(b.rj);
    const V rs = ri + rj;
    const V d = rs - dist;
    const V ai = ri - half * d, aj = rj - half * d;
    const V wix = in(b.wix), wiy = in(b.wiy), wiz = in(b.wiz);
    const V wjx = in(b.wjx), wjy = in(b.wjy), wjz = in(b.wjz);
    const V cix = wiy * nz - wiz * ny, ciy = wiz * nx - wix * nz, ciz = wix * ny - wiy * nx;
    const V cjx = wjy * nz - wjz * ny, cjy = wjz * nx - wjx * nz, cjz = wjx * ny - wjy * nx;
    const V vx = (in(b.vix) - ai * cix) - (in(b.vjx) + aj * cjx);
    const V vy = (in(b.viy) - ai * ciy) - (in(b.vjy) + aj * cjy);
    const V vz = (in(b.viz) - ai * ciz) - (in(b.vjz) + aj * cjz);
    const V r_star = ri * rj / rs;
    const V m_star = one / (in(b.inv_mi) + in(b.inv_mj));

    // Normal part.
    const V sqrt_rd = xsimd::sqrt(r_star * d);
    const V s_n = two * in(b.e_star) * sqrt_rd;
    const V s_t = eight * in(b.g_star) * sqrt_rd;
    const V c_n = k_damp * in(b.beta) * xsimd::sqrt(s_n * m_star);
    const V c_t = c_n * in(b.sq);
    const V v_n = vx * nx + vy * ny + vz * nz;
    const V f_n = two_thirds * s_n * d - c_n * v_n;
    const V vtx = vx - v_n * nx, vty = vy - v_n * ny, vtz = vz - v_n * nz;

    // Tangential law: the spring rotated into the tangent plane, length kept, incremented.
    const V x0 = in(b.hx), y0 = in(b.hy), z0 = in(b.hz);
    const V len0_sq = x0 * x0 + y0 * y0 + z0 * z0;
    const V xn = x0 * nx + y0 * ny + z0 * nz;
    const V x1 = x0 - xn * nx, y1 = y0 - xn * ny, z1 = z0 - xn * nz;
    const V len1_sq = x1 * x1 + y1 * y1 + z1 * z1;
    const V scale = xsimd::sqrt(len0_sq / len1_sq);  // used only where both are > 0
    const auto rotate = len0_sq > zero;
    const auto rescale = rotate & (len1_sq > zero);
    const V xx = xsimd::select(rescale, scale * x1, xsimd::select(rotate, x1, x0)) + dt * vtx;
    const V xy = xsimd::select(rescale, scale * y1, xsimd::select(rotate, y1, y0)) + dt * vty;
    const V xz = xsimd::select(rescale, scale * z1, xsimd::select(rotate, z1, z0)) + dt * vtz;

    const V e_before = in(b.he);
    const V m_st = -s_t;
    V ftx = m_st * xx - c_t * vtx, fty = m_st * xy - c_t * vty, ftz = m_st * xz - c_t * vtz;
    const V f_max = in(b.mu) * xsimd::abs(f_n);
    const V ft_sq = ftx * ftx + fty * fty + ftz * ftz;
    const auto slip = ft_sq > f_max * f_max;
    // Slip: the force on the Coulomb cone, carried by the spring.
    const V cap = f_max / xsimd::sqrt(ft_sq);
    const V sx = cap * ftx, sy = cap * fty, sz = cap * ftz;
    const V inv_st = one / s_t;
    const auto st_pos = s_t > zero;
    const V e_slip = xsimd::select(st_pos, half * (sx * sx + sy * sy + sz * sz) * inv_st, zero);
    const V e_stick = half * s_t * (xx * xx + xy * xy + xz * xz);
    const V e_after = xsimd::select(slip, e_slip, e_stick);
    const V m_inv_st = -inv_st;
    out(b.hx, xsimd::select(slip, xsimd::select(st_pos, m_inv_st * sx, zero), xx));
    out(b.hy, xsimd::select(slip, xsimd::select(st_pos, m_inv_st * sy, zero), xy));
    out(b.hz, xsimd::select(slip, xsimd::select(st_pos, m_inv_st * sz, zero), xz));
    out(b.he, e_after);
    ftx = xsimd::select(slip, sx, ftx);
    fty = xsimd::select(slip, sy, fty);
    ftz = xsimd::select(slip, sz, ftz);

    const V fx = f_n * nx + ftx, fy = f_n * ny + fty, fz = f_n * nz + ftz;
    V rx = zero, ry = zero, rz = zero;
    if constexpr (kRolling) {
      const V orx = wix - wjx, ory = wiy - wjy, orz = wiz - wjz;
      const V w_sq = orx * orx + ory * ory + orz * orz;
      const V mu_r = in(b.mu_r);
      const V m = -(mu_r * r_star * xsimd::abs(f_n) / xsimd::sqrt(w_sq));
      const auto roll = (mu_r > zero) & (w_sq > V(1e-24));  // |w_rel| > 1e-12 rad/s
      rx = xsimd::select(roll, m * orx, zero);
      ry = xsimd::select(roll, m * ory, zero);
      rz = xsimd::select(roll, m * orz, zero);
      out(b.rx, rx);
      out(b.ry, ry);
      out(b.rz, rz);
    }
    out(b.d_f, -((ftx * vtx + fty * vty + ftz * vtz) * dt) - (e_after - e_before));
    out(b.d_n, c_n * v_n * v_n * dt);
    out(b.e_el, e_after + four_15ths * s_n * d * d);
    out(b.fx, fx);
    out(b.fy, fy);
    out(b.fz, fz);
    // Torques: T_i = -a_i n x F + rolling, T_j = -a_j n x F - rolling (hm_batch_body).
    const V qx = ny * fz - nz * fy, qy = nz * fx - nx * fz, qz = nx * fy - ny * fx;
    const V m_ai = -ai, m_aj = -aj;
    out(b.tix, m_ai * qx + rx);
    out(b.tiy, m_ai * qy + ry);
    out(b.tiz, m_ai * qz + rz);
    out(b.tjx, m_aj * qx - rx);
    out(b.tjy, m_aj * qy - ry);
    out(b.tjz, m_aj * qz - rz);
  }
}

/// The batch on instruction set Arch, with the rolling part where a contact has it.
template <class Arch>
void hm_batch_simd(ContactBatch& b, double dt_s) {
  if (b.any_rolling)
    hm_batch_simd_body<Arch, true>(b, dt_s);
  else
    hm_batch_simd_body<Arch, false>(b, dt_s);
}

}  // namespace pdrig::sim::dem
