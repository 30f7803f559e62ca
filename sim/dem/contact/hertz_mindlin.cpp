// Hertz-Mindlin (no-slip) with tangential history and Coulomb limit, damping from the
// restitution coefficient (docs/model.md section 3; Tsuji et al. 1992; as LIGGGHTS
// `model hertz tangential history`):
//   S_n = 2 E* sqrt(R* d), S_t = 8 G* sqrt(R* d),
//   F_n = 4/3 E* sqrt(R*) d^1.5 - c_n v_n, c = -2 sqrt(5/6) beta sqrt(S m*).
// No tensile cut-off of the damped normal force (LIGGGHTS default). The scalar arithmetic
// is hertz_mindlin.hpp (normal part) and tangential.hpp (the tangential law); the batched
// kernels repeat it without branches, the reference loop below in plain C++ and
// hertz_mindlin_simd.hpp in explicit SIMD (AVX2, AVX-512F; x86-64 builds only, where the
// build defines PDRIG_DEM_SIMD_X86_64), one of them picked at run time (hm_target_chosen);
// each is tested against the scalar law bit for bit.
#include "sim/dem/contact/hertz_mindlin.hpp"

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace pdrig::sim::dem {

namespace {

// The batch target is chosen once, when the law is made (hm_target_chosen).
class HertzMindlin final : public ContactLaw {
 public:
  explicit HertzMindlin(HmTarget target) : target_(target) {}
  ContactForce evaluate(const ContactGeometry& g, ContactHistory& h, double dt_s) const override {
    return hertz_mindlin_force(g, h, dt_s);
  }
  void evaluate_batch(ContactBatch& b, double dt_s) const override { hertz_mindlin_batch(b, dt_s, target_); }
  std::string name() const override { return "hertz_mindlin"; }

 private:
  HmTarget target_;
};

// The reference batch: one loop of about 100 lines on purpose (over STYLE.md's ~100): the
// whole contact is one loop body, which the compiler vectorises across contacts as it
// stands (hertz_mindlin_simd.hpp repeats it with explicit SIMD).
template <bool kRolling>
[[gnu::always_inline]] inline void hm_batch_body(ContactBatch& b, double dt) {
  constexpr double k_damp = -1.8257418583505538;  // -2 sqrt(5/6), as hertz_mindlin_kernel
  const int n = b.n;
  for (int k = 0; k < n; ++k) {
    // Geometry as ContactLaw::evaluate_batch derives it.
    const double dist = std::sqrt(b.dist2[k]);
    const double inv_dist = 1.0 / dist;
    const double nx = inv_dist * b.dx[k], ny = inv_dist * b.dy[k], nz = inv_dist * b.dz[k];
    const double ri = b.ri[k], rj = b.rj[k];
    const double rs = ri + rj;
    const double d = rs - dist;
    const double ai = ri - 0.5 * d, aj = rj - 0.5 * d;
    const double wix = b.wix[k], wiy = b.wiy[k], wiz = b.wiz[k];
    const double wjx = b.wjx[k], wjy = b.wjy[k], wjz = b.wjz[k];
    // v_rel = (v_i - a_i w_i x n) - (v_j + a_j w_j x n)
    const double cix = wiy * nz - wiz * ny, ciy = wiz * nx - wix * nz, ciz = wix * ny - wiy * nx;
    const double cjx = wjy * nz - wjz * ny, cjy = wjz * nx - wjx * nz, cjz = wjx * ny - wjy * nx;
    const double vx = (b.vix[k] - ai * cix) - (b.vjx[k] + aj * cjx);
    const double vy = (b.viy[k] - ai * ciy) - (b.vjy[k] + aj * cjy);
    const double vz = (b.viz[k] - ai * ciz) - (b.vjz[k] + aj * cjz);
    const double r_star = ri * rj / rs;
    const double m_star = 1.0 / (b.inv_mi[k] + b.inv_mj[k]);

    // Normal part (hertz_mindlin_kernel).
    const double sqrt_rd = std::sqrt(r_star * d);
    const double s_n = 2.0 * b.e_star[k] * sqrt_rd;
    const double s_t = 8.0 * b.g_star[k] * sqrt_rd;
    const double c_n = k_damp * b.beta[k] * std::sqrt(s_n * m_star);
    const double c_t = c_n * b.sq[k];
    const double v_n = vx * nx + vy * ny + vz * nz;
    const double f_n = (2.0 / 3.0) * s_n * d - c_n * v_n;
    const double vtx = vx - v_n * nx, vty = vy - v_n * ny, vtz = vz - v_n * nz;

    // Tangential law (tangential_force): spring rotated into the tangent plane, length
    // kept; then the increment.
    const double x0 = b.hx[k], y0 = b.hy[k], z0 = b.hz[k];
    const double len0_sq = x0 * x0 + y0 * y0 + z0 * z0;
    const double xn = x0 * nx + y0 * ny + z0 * nz;
    const double x1 = x0 - xn * nx, y1 = y0 - xn * ny, z1 = z0 - xn * nz;
    const double len1_sq = x1 * x1 + y1 * y1 + z1 * z1;
    const double scale = std::sqrt(len0_sq / len1_sq);  // used only when both are > 0
    // Every operation runs for every lane and the branches of the scalar kernel become
    // selects (the vectoriser does not if-convert operations that may trap).
    const double x2 = scale * x1, y2 = scale * y1, z2 = scale * z1;
    const bool rotate = len0_sq > 0, rescale = rotate & (len1_sq > 0);
    double xx = rescale ? x2 : (rotate ? x1 : x0);
    double xy = rescale ? y2 : (rotate ? y1 : y0);
    double xz = rescale ? z2 : (rotate ? z1 : z0);
    xx = xx + dt * vtx;
    xy = xy + dt * vty;
    xz = xz + dt * vtz;

    const double e_before = b.he[k];
    double ftx = (-s_t) * xx - c_t * vtx, fty = (-s_t) * xy - c_t * vty, ftz = (-s_t) * xz - c_t * vtz;
    const double f_max = b.mu[k] * std::abs(f_n);
    const double ft_sq = ftx * ftx + fty * fty + ftz * ftz;
    const bool slip = ft_sq > f_max * f_max;
    // Slip: force on the Coulomb cone, carried by the spring (computed for all, selected).
    const double cap = f_max / std::sqrt(ft_sq);
    const double sx = cap * ftx, sy = cap * fty, sz = cap * ftz;
    const double inv_st = 1.0 / s_t;
    const bool st_pos = s_t > 0;
    const double e_slip_st = 0.5 * (sx * sx + sy * sy + sz * sz) * inv_st;
    const double e_slip = st_pos ? e_slip_st : 0.0;
    const double e_stick = 0.5 * s_t * (xx * xx + xy * xy + xz * xz);
    const double e_after = slip ? e_slip : e_stick;
    const double m_inv_st = -inv_st;
    const double kx = m_inv_st * sx, ky = m_inv_st * sy, kz = m_inv_st * sz;
    b.hx[k] = slip ? (st_pos ? kx : 0.0) : xx;
    b.hy[k] = slip ? (st_pos ? ky : 0.0) : xy;
    b.hz[k] = slip ? (st_pos ? kz : 0.0) : xz;
    b.he[k] = e_after;
    ftx = slip ? sx : ftx;
    fty = slip ? sy : fty;
    ftz = slip ? sz : ftz;

    const double fx = f_n * nx + ftx, fy = f_n * ny + fty, fz = f_n * nz + ftz;
    double rx = 0, ry = 0, rz = 0;
    if constexpr (kRolling) {
      const double orx = wix - wjx, ory = wiy - wjy, orz = wiz - wjz;
      const double w_sq = orx * orx + ory * ory + orz * orz;
      const double m = -(b.mu_r[k] * r_star * std::abs(f_n) / std::sqrt(w_sq));
      const bool roll = (b.mu_r[k] > 0) & (w_sq > 1e-24);  // |w_rel| > 1e-12 rad/s
      const double mx = m * orx, my = m * ory, mz = m * orz;
      rx = roll ? mx : 0.0;
      ry = roll ? my : 0.0;
      rz = roll ? mz : 0.0;
      b.rx[k] = rx;
      b.ry[k] = ry;
      b.rz[k] = rz;
    }
    b.d_f[k] = -((ftx * vtx + fty * vty + ftz * vtz) * dt) - (e_after - e_before);
    b.d_n[k] = c_n * v_n * v_n * dt;
    b.e_el[k] = e_after + (4.0 / 15.0) * s_n * d * d;
    b.fx[k] = fx;
    b.fy[k] = fy;
    b.fz[k] = fz;
    // Torques: the contact point lies -a_i n from i and +a_j n from j, so T_i = -a_i n x F
    // and T_j = (a_j n) x (-F) = -a_j n x F; the rolling torque acts on i, its negative on j.
    const double qx = ny * fz - nz * fy, qy = nz * fx - nx * fz, qz = nx * fy - ny * fx;
    b.tix[k] = (-ai) * qx + rx;
    b.tiy[k] = (-ai) * qy + ry;
    b.tiz[k] = (-ai) * qz + rz;
    b.tjx[k] = (-aj) * qx - rx;
    b.tjy[k] = (-aj) * qy - ry;
    b.tjz[k] = (-aj) * qz - rz;
  }
}

}  // namespace

const char* hm_target_name(HmTarget t) {
  switch (t) {
    case HmTarget::reference: return "reference";
    case HmTarget::avx2: return "avx2";
    case HmTarget::avx512: return "avx512";
  }
  return "?";
}

// The SIMD targets exist in x86-64 builds only (sim/dem/CMakeLists.txt, PDRIG_DEM_SIMD).
bool hm_target_built(HmTarget t) {
#if defined(PDRIG_DEM_SIMD_X86_64)
  (void)t;
  return true;
#else
  return t == HmTarget::reference;
#endif
}

// GCC's CPU test also checks that the operating system saves the vector registers (XGETBV).
bool hm_target_supported(HmTarget t) {
  switch (t) {
    case HmTarget::reference: return true;
#if defined(PDRIG_DEM_SIMD_X86_64) && defined(__GNUC__)
    case HmTarget::avx2: return __builtin_cpu_supports("avx2");
    case HmTarget::avx512: return __builtin_cpu_supports("avx512f");
#else
    default: return false;
#endif
  }
  return false;
}

HmTarget hm_target_chosen() {
  constexpr HmTarget kAll[] = {HmTarget::avx512, HmTarget::avx2, HmTarget::reference};
  const char* env = std::getenv("PDRIG_DEM_KERNEL");
  if (env == nullptr || *env == '\0') {
    for (HmTarget t : kAll)
      if (hm_target_supported(t)) return t;
  }
  for (HmTarget t : kAll)
    if (std::strcmp(env, hm_target_name(t)) == 0) {
      if (!hm_target_built(t))
        throw std::runtime_error(std::string("PDRIG_DEM_KERNEL = ") + env +
                                 ": not in this build (built without the x86-64 SIMD kernels, PDRIG_DEM_SIMD OFF)");
      if (!hm_target_supported(t))
        throw std::runtime_error(std::string("PDRIG_DEM_KERNEL = ") + env + ": this CPU lacks its instructions");
      return t;
    }
  throw std::runtime_error(std::string("PDRIG_DEM_KERNEL = ") + env + ": unknown (known: reference, avx2, avx512)");
}

void hertz_mindlin_batch(ContactBatch& b, double dt_s, HmTarget target) {
  switch (target) {
#if defined(PDRIG_DEM_SIMD_X86_64)
    case HmTarget::avx512: hertz_mindlin_batch_avx512(b, dt_s); return;
    case HmTarget::avx2: hertz_mindlin_batch_avx2(b, dt_s); return;
#else
    case HmTarget::avx512:
    case HmTarget::avx2: break;  // not built: never supported, so never chosen
#endif
    case HmTarget::reference: break;
  }
  if (b.any_rolling)
    hm_batch_body<true>(b, dt_s);
  else
    hm_batch_body<false>(b, dt_s);
}

std::unique_ptr<ContactLaw> make_hertz_mindlin(const config::Params& params) {
  params.finish();  // no parameters beyond the materials
  return std::make_unique<HertzMindlin>(hm_target_chosen());
}

}  // namespace pdrig::sim::dem
