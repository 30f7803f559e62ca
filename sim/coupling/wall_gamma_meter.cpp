#include "sim/coupling/wall_gamma_meter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "config/value_text.hpp"

namespace pdrig::sim::coupling {

WallGammaMeter::WallGammaMeter(const dem::WallMesh& walls, const Eigen::Vector3d& o, double nominal_speed_rad_per_s,
                               const Eigen::Vector3d& gravity_m_per_s2, double friction)
    : omega_n_(nominal_speed_rad_per_s) {
  if (!(friction >= 0))
    throw std::invalid_argument("wall Gamma: friction " + config::value_text(friction) + ": must be >= 0");
  p_.reserve(walls.vertices_m.size());
  for (const auto& v : walls.vertices_m) p_.emplace_back(v.x() - o.x(), v.y() - o.y());
  weight_.assign(p_.size(), 0.0);
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& t : walls.triangles) {
    const auto& v = walls.vertices_m;
    const double area = 0.5 * (v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).norm();
    for (int k : t) weight_[k] += area / 3;
    centroid += area * (p_[t[0]] + p_[t[1]] + p_[t[2]]) / 3.0;
    total_weight_ += area;
  }
  if (!(total_weight_ > 0)) throw std::invalid_argument("wall Gamma: the wall mesh has no area");
  centroid /= total_weight_;
  out_.radius_m = centroid.norm();
  if (out_.radius_m > 0) e_r_ = centroid / out_.radius_m;
  out_.centrifugal_m_per_s2 = omega_n_ * omega_n_ * out_.radius_m;
  out_.gravity_m_per_s2 = gravity_m_per_s2.head<2>().norm();
  out_.field_m_per_s2 = out_.centrifugal_m_per_s2 - out_.gravity_m_per_s2;
  out_.friction = friction;
}

void WallGammaMeter::add(const GearMotion& g, const Eigen::VectorXd* vertex_elastic) {
  if (vertex_elastic && vertex_elastic->size() != static_cast<Eigen::Index>(3 * p_.size()))
    throw std::invalid_argument("wall Gamma: " + std::to_string(vertex_elastic->size()) +
                                " vertex accelerations for " + std::to_string(p_.size()) + " wall vertices (3 each)");
  const double c = std::cos(g.angle_rad), s = std::sin(g.angle_rad);
  const Eigen::Vector2d& ac = g.centre_acceleration_m_per_s2;
  // The axis origin's acceleration in the gear-fixed axes: R(theta)^T a_c plus the elastic part.
  const Eigen::Vector3d a0 = Eigen::Vector3d(c * ac.x() + s * ac.y(), -s * ac.x() + c * ac.y(), 0.0) +
                             g.wall_elastic_acceleration_m_per_s2;
  const double alpha = g.angular_acceleration_rad_per_s2 + g.wall_elastic_angular_acceleration_rad_per_s2;
  const double dw2 = g.speed_rad_per_s * g.speed_rad_per_s - omega_n_ * omega_n_;
  const Eigen::Vector2d e_t(-e_r_.y(), e_r_.x());
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < p_.size(); ++k) {
    const Eigen::Vector2d& p = p_[k];
    Eigen::Vector3d a = a0 + Eigen::Vector3d(-alpha * p.y() - dw2 * p.x(), alpha * p.x() - dw2 * p.y(), 0.0);
    if (vertex_elastic) a += vertex_elastic->segment<3>(static_cast<Eigen::Index>(3 * k));
    const Eigen::Vector3d comp(a.head<2>().dot(e_r_), a.head<2>().dot(e_t), a.z());
    sq += weight_[k] * comp.cwiseAbs2();
    out_.radial_peak_m_per_s2 = std::max(out_.radial_peak_m_per_s2, std::abs(comp[0]));
    out_.tangential_peak_m_per_s2 = std::max(out_.tangential_peak_m_per_s2, std::abs(comp[1]));
    out_.axial_peak_m_per_s2 = std::max(out_.axial_peak_m_per_s2, std::abs(comp[2]));
  }
  sum_sq_ += sq;
  ++out_.samples;
}

std::optional<WallGamma> WallGammaMeter::result() const {
  if (out_.samples == 0) return std::nullopt;
  WallGamma r = out_;
  const Eigen::Vector3d rms = (sum_sq_ / (total_weight_ * static_cast<double>(r.samples))).cwiseSqrt();
  r.radial_rms_m_per_s2 = rms[0];
  r.tangential_rms_m_per_s2 = rms[1];
  r.axial_rms_m_per_s2 = rms[2];
  return r;
}

}  // namespace pdrig::sim::coupling
