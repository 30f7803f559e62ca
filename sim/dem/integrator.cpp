// The DEM engine's force pass and time integration (docs/model.md section 3): velocity
// Verlet (kick-drift-kick) with the closing half kick of one step fused with the opening
// half kick and the drift of the next, run with the force evaluation in one parallel
// region until a list build is due. Per step: (1) pair forces, each thread on its own
// blocks of particles; (2) the partner shares gathered, wall and body forces, the kicks,
// the drift and the list-displacement test; then the step's sums on thread 0 (threading
// and bit-reproducibility: engine.hpp).
// The torques' work in the energy book: a torque T of step n acts on the spin in both half
// kicks, so its work over the step is T . w_n dt with w_n = (w_{n-1/2} + w_{n+1/2}) / 2, the
// full-step spin after the closing half kick (exactly the change of the spin's kinetic
// energy from w_{n-1/2} to w_{n+1/2}), not the half-step spin w_{n-1/2} the force
// evaluation sees. It matters where the spin chatters: the constant rolling torque of a
// pinned sphere flips its spin's sign every step, and with w_{n-1/2} the book added
// |M_r| |w| dt per step for a torque that does about no work, and as much again through the
// friction force's lever torque (its work on the chattering contact point). So: (1) each
// particle sums the rolling torques M_r,i it receives (pairs: flush_batch and the partners'
// rolling shares; walls: wall_forces, which books the wall's part +M_r . w_wall dt), and
// the update pass books -M_r,i . w_i,n dt as rolling dissipation; (2) the contacts'
// friction book takes the lever torques' work with w_{n-1/2} (the spin part of -F_t . v_t dt
// is -T_lever . w_{n-1/2} dt), so the update pass adds -T_lever,i . (w_i,n - w_{n-1/2}) dt
// to it, T_lever,i the particle's contact torques less M_r,i (the normal force has no
// lever torque). Only the book changes: the trajectory's arithmetic is untouched.
// The partners' sums: a pair's force and torque on its partner j (j > owner i) are added
// straight into j's partner sums (partner_force_, partner_torque_, partner_rolling_), which
// the update pass adds to j's own sum and clears. Storing a 48-byte share per pair instead
// made the full damper's working set (38 MB) exceed the last-level cache: the sums cut it to
// about 26 MB and the step's time by about a fifth (bench/dem/README.md, "What limits the full
// damper"). The order of every sum stays independent of the thread count: each thread runs
// its owners in decreasing order, so j's partner sum adds its owners from the largest down;
// a partner in a later thread's range gets a share (by slot) instead, and its update adds
// those shares after its own thread's sum, again from the largest owner down (those owners
// lie in earlier ranges, so they are the smallest): one order, owners decreasing, whatever the
// split. Each particle's force = its own pairs' sum (partners increasing) + its partner sum.
#include <algorithm>
#include <atomic>

#include "sim/dem/engine.hpp"
#include "sim/dem/thread_team.hpp"

namespace pdrig::sim::dem {

// What every thread of one force pass reads, and the team's shared state.
struct Engine::PassContext {
  std::ptrdiff_t n = 0, blocks = 0;
  long long nsteps = 0;
  After last_after = After::none;
  bool walls = false, rotating = false;
  double w = 0, w_dot = 0;  // frame speed [rad/s] and its rate [rad/s^2] (co-rotating)
  int nmat = 0;
  std::vector<const PairConstants*> pair_table;  // a * nmat + b; null where not defined
  const PairConstants* uniform = nullptr;  // all particles of one material: its pair
  std::atomic<long long> step_contacts{0};
  std::atomic<int> rebuild{0};
  TeamBarrier barrier;
  long long done = 0;  // steps run (thread 0 writes between barriers)
  bool stop = false;
};

// One step of a pass: what the update pass does after the forces.
struct Engine::StepPlan {
  After after;
  bool collect_walls;  // list the blocks' wall contacts for the step's wall-load sums
  double kick;         // closing half kick (+ the next opening half: kick_drift) [s]
  MeshPose next;       // mesh pose at the drifted positions' time
};

void Engine::compute_forces() {
  bool rebuild = false;
  force_pass(After::none, 1, rebuild);
  accumulate_wall_loads();
  forces_valid_ = true;
}

long long Engine::force_pass(After last_after, long long nsteps, bool& rebuild_needed, bool open_first) {
  PassContext ctx;
  ctx.n = static_cast<std::ptrdiff_t>(pos_.size());
  ctx.blocks = (ctx.n + kBlock - 1) / kBlock;
  ctx.nsteps = nsteps;
  ctx.last_after = last_after;
  ctx.walls = !mesh_.triangles.empty();
  ctx.rotating = frame_.kind == FrameKind::co_rotating;
  ctx.w = frame_.speed_rad_per_s;
  ctx.w_dot = frame_.prescribed ? frame_.angular_acceleration_rad_per_s2 : 0.0;
  ctx.nmat = materials_.size();
  ctx.pair_table.assign(ctx.nmat * ctx.nmat, nullptr);
  for (int a = 0; a < ctx.nmat; ++a)
    for (int b = 0; b < ctx.nmat; ++b)
      if (materials_.has_pair(a, b)) ctx.pair_table[a * ctx.nmat + b] = &materials_.pair(a, b);
  if (ctx.n > 0 && std::all_of(material_.begin(), material_.end(), [&](int m) { return m == material_[0]; }))
    ctx.uniform = ctx.pair_table[material_[0] * ctx.nmat + material_[0]];
  block_sums_.assign(ctx.blocks, BlockSums{});
  if (partner_force_.size() != pos_.size()) {  // zero between passes; sized with the particles
    partner_force_.assign(pos_.size(), Vec3::Zero());
    partner_torque_.assign(pos_.size(), Vec3::Zero());
  }
  if (rolling_ && partner_rolling_.size() != pos_.size()) partner_rolling_.assign(pos_.size(), Vec3::Zero());

// One parallel region for the steps up to the next list build: per step the pair pass,
// a barrier, the update pass, a barrier, the step's bookkeeping on thread 0, a barrier.
#pragma omp parallel if (ctx.n >= kParallelMin)
  {
    const int team = team_size(), tid = team_rank();
    ContactBatch batch;  // per thread
    if (ctx.uniform)  // one material pair for every contact: its constants fill the batch once
      for (int k = 0; k < ContactBatch::kCap; ++k) batch.set_constants(k, *ctx.uniform);
    // Each thread runs its own range of blocks (block_partition.hpp), rebalanced here from
    // the times of the last region. Sums stay per block, so the bits do not depend on
    // which thread ran which block.
    if (tid == 0) {
      blocks_.rebalance(ctx.blocks, team);
      if (ctx.walls && wall_book_.keeps_sums()) wall_book_.resize_blocks(ctx.blocks);
      count_cross_shares(ctx, team);
    }
    ctx.barrier.wait(team);
    if (!open_first || open_step(ctx, tid, team)) run_steps(ctx, batch, tid, team);
  }
  rebuild_needed = ctx.rebuild.load() != 0;
  if (ctx.done > 0) pair_forces_kept_ = keep_pair_forces_;
  return ctx.done;
}

// The first step's opening half kick and drift (the mesh pose is already the new time's).
// Returns false, the same on every thread, if they make a list build due (or the lists
// are invalid): the region then ends before any force evaluation.
bool Engine::open_step(PassContext& ctx, int tid, int team) {
  const double half_dt = 0.5 * opt_.dt_s;
  int flag = 0;
  for (std::ptrdiff_t c = blocks_.begin(tid); c < blocks_.end(tid); ++c) {
    const std::ptrdiff_t i_end = std::min(ctx.n, (c + 1) * kBlock);
    for (std::ptrdiff_t i = c * kBlock; i < i_end; ++i) {
      vel_[i] += half_dt * inv_mass_[i] * force_[i];
      omega_[i] += half_dt * inv_inertia_[i] * torque_[i];
      drift(pos_[i], vel_[i]);
      if (moved_beyond_skin(i, pose_)) flag = 1;
    }
  }
  if (flag || !lists_valid_) ctx.rebuild.store(1, std::memory_order_relaxed);
  ctx.barrier.wait(team);
  return ctx.rebuild.load(std::memory_order_relaxed) == 0;
}

Engine::StepPlan Engine::plan_step(const PassContext& ctx, long long step) const {
  StepPlan plan;
  plan.after = step + 1 == ctx.nsteps ? ctx.last_after : After::kick_drift;
  plan.collect_walls = ctx.walls && wall_book_.keeps_sums() && plan.after != After::none;
  plan.kick = plan.after == After::kick_drift ? opt_.dt_s : 0.5 * opt_.dt_s;
  plan.next = mesh_pose_at(time_s_ + opt_.dt_s);
  return plan;
}

// Per particle, how many of its first partner slots belong to owners in an earlier thread's
// range (shares, not partner sums: top of this file), for the split just made; zero for
// one thread. Recounted when the split or the lists change.
void Engine::count_cross_shares(const PassContext& ctx, int team) {
  std::vector<std::ptrdiff_t> ends(team);
  for (int t = 0; t < team; ++t) ends[t] = std::min(ctx.n, blocks_.end(t) * kBlock);
  if (cross_build_ == stats_.list_builds && cross_ends_ == ends && static_cast<std::ptrdiff_t>(cross_count_.size()) == ctx.n) return;
  cross_count_.assign(ctx.n, 0);
  const std::ptrdiff_t listed = std::min<std::ptrdiff_t>(ctx.n, static_cast<std::ptrdiff_t>(pairs_.offset.size()) - 1);
  std::ptrdiff_t i = 0;
  for (int t = 0; t + 1 < team; ++t)
    for (; i < std::min(ends[t], listed); ++i)
      for (int p = pairs_.offset[i]; p < pairs_.offset[i + 1]; ++p)
        if (pairs_.j[p] >= ends[t]) ++cross_count_[pairs_.j[p]];
  cross_build_ = stats_.list_builds;
  cross_ends_ = std::move(ends);
}

void Engine::run_steps(PassContext& ctx, ContactBatch& batch, int tid, int team) {
  const std::ptrdiff_t mine_end = std::min(ctx.n, blocks_.end(tid) * kBlock);
  for (long long step = 0;; ++step) {
    const StepPlan plan = plan_step(ctx, step);
    long long contacts = 0;
    for (std::ptrdiff_t c = blocks_.end(tid) - 1; c >= blocks_.begin(tid); --c) {  // owners decreasing
      const BlockTimer timer(blocks_, c);
      block_sums_[c] = pair_forces(ctx, batch, c, mine_end, contacts);
    }
    ctx.step_contacts.fetch_add(contacts, std::memory_order_relaxed);
    ctx.barrier.wait(team);
    int flag = 0;
    for (std::ptrdiff_t c = blocks_.begin(tid); c < blocks_.end(tid); ++c) {
      const BlockTimer timer(blocks_, c);
      update_block(ctx, plan, c, flag);
    }
    if (flag) ctx.rebuild.store(1, std::memory_order_relaxed);
    ctx.barrier.wait(team);
    if (tid == 0) {
      end_of_step(plan.after);
      stats_.pair_contacts = ctx.step_contacts.exchange(0, std::memory_order_relaxed);
      ctx.done = step + 1;
      ctx.stop = ctx.done == ctx.nsteps || ctx.rebuild.load(std::memory_order_relaxed) != 0;
    }
    ctx.barrier.wait(team);
    if (ctx.stop) return;
  }
}

// The pair forces of one block's owners, in decreasing order, on the owners themselves (from
// zero) and into the partners' sums, or shares for partners at or beyond `mine_end` (a later
// thread's). (1) The distance test of every listed pair, touching pairs appended to the batch
// without a branch (most listed pairs touch in a pinned bed, in no predictable pattern);
// (2) per full batch flush_batch().
BlockSums Engine::pair_forces(const PassContext& ctx, ContactBatch& batch, std::ptrdiff_t c, std::ptrdiff_t mine_end,
                              long long& contacts) {
  const Vec3* const pos = pos_.data();
  const double* const radius = radius_.data();
  const int* const offset = pairs_.offset.data();
  const int* const partner = pairs_.j.data();
  ContactHistory* const hist = pairs_.history.data();
  PairList::Share* const share = pairs_.share.data();
  const int* const slot = pairs_.slot.data();
  unsigned char* const active = pairs_.active.data();
  const PeriodicAxis z = z_;
  const bool keep = keep_pair_forces_;
  const std::ptrdiff_t i_begin = c * kBlock, i_end = std::min(ctx.n, (c + 1) * kBlock);
  for (std::ptrdiff_t i = i_begin; i < i_end; ++i) {
    force_[i] = Vec3::Zero();
    torque_[i] = Vec3::Zero();
  }
  if (rolling_)
    for (std::ptrdiff_t i = i_begin; i < i_end; ++i) rolling_torque_[i] = Vec3::Zero();
  BlockSums sums;
  int nb = 0;
  for (std::ptrdiff_t i = i_end - 1; i >= i_begin; --i) {
    const double xx = pos[i].x(), xy = pos[i].y(), xz = pos[i].z();
    const double ri = radius[i];
    const int p_end = offset[i + 1];
    for (int p = offset[i]; p < p_end; ++p) {
      const int j = partner[p];
      const double dx = xx - pos[j].x(), dy = xy - pos[j].y();
      const double dz = z.min_image(xz - pos[j].z());
      const double rs = ri + radius[j];
      const double dist2 = dx * dx + dy * dy + dz * dz;
      const bool touch = dist2 < rs * rs;
      batch.pair[nb] = p;
      batch.owner[nb] = static_cast<int>(i);
      batch.partner[nb] = j;
      batch.dx[nb] = dx;
      batch.dy[nb] = dy;
      batch.dz[nb] = dz;
      batch.dist2[nb] = dist2;
      nb += touch;
      // Only pairs that were touching need clearing: most listed pairs are not in
      // contact, and not writing them saves most of the loop's memory traffic.
      // A share (partner in a later thread's range, or kept for pair_contacts) is read
      // whether or not the pair touches: cleared when it does not. One rarely taken branch.
      const unsigned char was = active[p];
      active[p] = touch;
      const unsigned char shared = static_cast<unsigned char>((j >= mine_end) | keep);
      if ((was | shared) & !touch) {
        if (was) hist[p] = ContactHistory{};
        if (shared) {
          share[slot[p]] = PairList::Share{Vec3::Zero(), Vec3::Zero()};
          if (rolling_) pairs_.rolling_share[slot[p]] = Vec3::Zero();
        }
      }
      if (nb == ContactBatch::kCap) {
        flush_batch(ctx, batch, nb, mine_end, sums, contacts);
        nb = 0;
      }
    }
  }
  flush_batch(ctx, batch, nb, mine_end, sums, contacts);
  return sums;
}

// The bodies' state of the batch's contacts gathered, the law's batch evaluation, then the
// results added to the owners in pair order (the order and arithmetic of a per-pair
// loop), to the partners' sums (shares for partners at or beyond `mine_end`), and the
// energies to the block's sums.
void Engine::flush_batch(const PassContext& ctx, ContactBatch& batch, int nb, std::ptrdiff_t mine_end, BlockSums& cs,
                         long long& contacts) {
  if (nb == 0) return;
  const Vec3* const vel = vel_.data();
  const Vec3* const omega = omega_.data();
  Vec3* const force = force_.data();
  Vec3* const torque = torque_.data();
  const double* const radius = radius_.data();
  const double* const inv_mass = inv_mass_.data();
  const int* const material = material_.data();
  ContactHistory* const hist = pairs_.history.data();
  PairList::Share* const share = pairs_.share.data();
  const int* const slot = pairs_.slot.data();
  Vec3* const partner_force = partner_force_.data();
  Vec3* const partner_torque = partner_torque_.data();
  const bool keep = keep_pair_forces_;
  batch.n = nb;
  bool any_rolling = false;
  constexpr int kAhead = 6;  // partners' state is scattered: fetch a few contacts ahead
  for (int k = 0; k < std::min(nb, kAhead); ++k) {
    __builtin_prefetch(&vel[batch.partner[k]]);
    __builtin_prefetch(&omega[batch.partner[k]]);
    __builtin_prefetch(&hist[batch.pair[k]]);
  }
  for (int k = 0; k < nb; ++k) {
    if (k + kAhead < nb) {
      __builtin_prefetch(&vel[batch.partner[k + kAhead]]);
      __builtin_prefetch(&omega[batch.partner[k + kAhead]]);
      __builtin_prefetch(&hist[batch.pair[k + kAhead]]);
    }
    const int i = batch.owner[k], j = batch.partner[k], p = batch.pair[k];
    batch.ri[k] = radius[i];
    batch.rj[k] = radius[j];
    batch.inv_mi[k] = inv_mass[i];
    batch.inv_mj[k] = inv_mass[j];
    batch.vix[k] = vel[i].x(); batch.viy[k] = vel[i].y(); batch.viz[k] = vel[i].z();
    batch.vjx[k] = vel[j].x(); batch.vjy[k] = vel[j].y(); batch.vjz[k] = vel[j].z();
    batch.wix[k] = omega[i].x(); batch.wiy[k] = omega[i].y(); batch.wiz[k] = omega[i].z();
    batch.wjx[k] = omega[j].x(); batch.wjy[k] = omega[j].y(); batch.wjz[k] = omega[j].z();
    const ContactHistory& h = hist[p];
    batch.hx[k] = h.tangential_m.x(); batch.hy[k] = h.tangential_m.y(); batch.hz[k] = h.tangential_m.z();
    batch.he[k] = h.tangential_energy_j;
    if (ctx.uniform) continue;  // constants filled once, at the start of the region
    const PairConstants& pc = *ctx.pair_table[material[i] * ctx.nmat + material[j]];  // checked in prepare()
    batch.set_constants(k, pc);
    any_rolling |= pc.rolling_friction > 0;
  }
  batch.any_rolling = ctx.uniform ? ctx.uniform->rolling_friction > 0 : any_rolling;
  law_->evaluate_batch(batch, opt_.dt_s);
  // The owner's sums stay in registers while its contacts follow one another.
  int cur = batch.owner[0];
  double fx = force[cur].x(), fy = force[cur].y(), fz = force[cur].z();
  double tx = torque[cur].x(), ty = torque[cur].y(), tz = torque[cur].z();
  for (int k = 0; k < nb; ++k) {
    const int i = batch.owner[k], p = batch.pair[k];
    if (i != cur) {
      force[cur] = Vec3(fx, fy, fz);
      torque[cur] = Vec3(tx, ty, tz);
      cur = i;
      fx = force[i].x(); fy = force[i].y(); fz = force[i].z();
      tx = torque[i].x(); ty = torque[i].y(); tz = torque[i].z();
    }
    ContactHistory& h = hist[p];
    h.tangential_m = Vec3(batch.hx[k], batch.hy[k], batch.hz[k]);
    h.tangential_energy_j = batch.he[k];
    fx += batch.fx[k]; fy += batch.fy[k]; fz += batch.fz[k];
    tx += batch.tix[k]; ty += batch.tiy[k]; tz += batch.tiz[k];
    const Vec3 f_j(-batch.fx[k], -batch.fy[k], -batch.fz[k]), t_j(batch.tjx[k], batch.tjy[k], batch.tjz[k]);
    const int j = batch.partner[k];
    if (j < mine_end) {
      partner_force[j] += f_j;
      partner_torque[j] += t_j;
    }
    if ((j >= mine_end) | keep) share[slot[p]] = PairList::Share{f_j, t_j};
    cs.e_el += batch.e_el[k];
    cs.d_n += batch.d_n[k];
    cs.d_f += batch.d_f[k];
  }
  force[cur] = Vec3(fx, fy, fz);
  torque[cur] = Vec3(tx, ty, tz);
  contacts += nb;
  if (!batch.any_rolling) return;  // no contact of the batch has rolling resistance
  Vec3* const rolling = rolling_torque_.data();
  Vec3* const rolling_share = pairs_.rolling_share.data();
  for (int k = 0; k < nb; ++k) {
    rolling[batch.owner[k]] += Vec3(batch.rx[k], batch.ry[k], batch.rz[k]);
    const Vec3 r_j(-batch.rx[k], -batch.ry[k], -batch.rz[k]);
    const int j = batch.partner[k];
    if (j < mine_end) partner_rolling_[j] += r_j;
    if ((j >= mine_end) | keep) rolling_share[slot[batch.pair[k]]] = r_j;
  }
}

// Body forces: gravity (turned into the frame) and, in a co-rotating frame, the
// fictitious forces; their work to the block's sums.
[[gnu::always_inline]] inline void Engine::add_body_forces(const PassContext& ctx, std::ptrdiff_t i, BlockSums& cs) {
  const double w = ctx.w, w_dot = ctx.w_dot;
  Vec3 a_body = frame_body_accel_;
  if (ctx.rotating) {
    const Vec3 r = pos_[i] - frame_.axis_origin_m;
    a_body += Vec3(w * w * r.x(), w * w * r.y(), 0.0) + Vec3(2.0 * w * vel_[i].y(), -2.0 * w * vel_[i].x(), 0.0);
    // Euler force -w' z x r of a frame whose speed changes (prescribed frames only).
    a_body += Vec3(w_dot * r.y(), -w_dot * r.x(), 0.0);
    // Spin relative to the frame: I dw/dt = T - I (W x w) - I W' (W x w does no work).
    torque_[i] -= Vec3(-w * omega_[i].y(), w * omega_[i].x(), w_dot) / inv_inertia_[i];
  }
  force_[i] += mass_[i] * a_body;
  cs.w_body += mass_[i] * a_body.dot(vel_[i]) * opt_.dt_s;
}

// The second pass over one block: each particle's force completed (partner shares, walls,
// body forces), then what `plan.after` says: kicks, drift and the list-displacement test.
void Engine::update_block(const PassContext& ctx, const StepPlan& plan, std::ptrdiff_t c, int& rebuild_flag) {
  Vec3* const pos = pos_.data();
  Vec3* const vel = vel_.data();
  Vec3* const omega = omega_.data();
  Vec3* const force = force_.data();
  Vec3* const torque = torque_.data();
  const double* const inv_mass = inv_mass_.data();
  const PairList::Share* const share = pairs_.share.data();
  const int* const partner_offset = pairs_.partner_offset.data();
  const int* const cross_count = cross_count_.data();
  // A local copy, written back once: neighbouring blocks run on other threads, and
  // per-particle updates of a shared cache line would bounce it between cores.
  BlockSums cs = block_sums_[c];
  if (plan.collect_walls) wall_book_.block(c).clear();
  const std::ptrdiff_t i_end = std::min(ctx.n, (c + 1) * kBlock);
  for (std::ptrdiff_t i = c * kBlock; i < i_end; ++i) {
    // The partner sum, then the shares of earlier threads' owners, owners decreasing (top of
    // this file); the sums cleared for the next pass.
    const int q_cross = partner_offset[i] + cross_count[i];
    Vec3 pf = partner_force_[i], pt = partner_torque_[i];
    for (int q = q_cross - 1; q >= partner_offset[i]; --q) {
      pf += share[q].force_n;
      pt += share[q].torque_nm;
    }
    force[i] += pf;
    torque[i] += pt;
    partner_force_[i] = Vec3::Zero();
    partner_torque_[i] = Vec3::Zero();
    if (rolling_) {
      Vec3 pr = partner_rolling_[i];
      for (int q = q_cross - 1; q >= partner_offset[i]; --q) pr += pairs_.rolling_share[q];
      rolling_torque_[i] += pr;  // wall_forces adds the walls' below
      partner_rolling_[i] = Vec3::Zero();
    }
    if (ctx.walls) {
      // A particle's wall slots are far apart in memory: fetch those a few particles on.
      constexpr std::ptrdiff_t kWallAhead = 4;
      if (i + kWallAhead < i_end && wall_count_[i + kWallAhead] != 0) __builtin_prefetch(&wall_slots_[i + kWallAhead]);
      if (cand_offset_[i] != cand_offset_[i + 1] || wall_count_[i] != 0) wall_forces(i, cs);
      if (plan.collect_walls)
        for (int a = 0; a < wall_count_[i]; ++a) wall_book_.block(c).push_back(wall_load_entry(wall_slots_[i][a]));
    }
    const Vec3 t_contact = torque[i];  // pairs and walls: lever torques and rolling
    add_body_forces(ctx, i, cs);
    if (plan.after == After::none) continue;
    {  // the torques' work with the full-step spin (top of this file, (1) and (2))
      const Vec3 dw = (0.5 * opt_.dt_s) * inv_inertia_[i] * torque[i];  // w_n - w_{n-1/2}
      if (rolling_) {
        cs.d_r -= rolling_torque_[i].dot(omega[i] + dw) * opt_.dt_s;
        cs.d_f -= (t_contact - rolling_torque_[i]).dot(dw) * opt_.dt_s;
      } else {
        cs.d_f -= t_contact.dot(dw) * opt_.dt_s;
      }
    }
    // Velocity Verlet: the closing half kick of this step (plus the next opening one).
    vel[i] += plan.kick * inv_mass[i] * force[i];
    omega[i] += plan.kick * inv_inertia_[i] * torque[i];
    if (plan.after != After::kick_drift) continue;
    drift(pos[i], vel[i]);
    // Displacement relative to the cavity since the build, for both lists (see build_lists).
    if (moved_beyond_skin(i, plan.next)) rebuild_flag = 1;
  }
  block_sums_[c] = cs;
}

void Engine::end_of_step(After after) {
  energy_.add(block_sums_, after != After::none);
  if (after == After::none) return;
  if (wall_book_.keeps_sums() && !mesh_.triangles.empty()) {
    wall_book_.add_blocks_to_sums();
    stats_.wall_contacts = wall_book_.contacts();
  }
  if (after == After::kick_drift) {  // positions drifted to the next step's time
    time_s_ += opt_.dt_s;
    update_mesh_transform();
  }
}

}  // namespace pdrig::sim::dem
