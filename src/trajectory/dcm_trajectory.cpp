#include "trajectory/dcm_trajectory.hpp"

#include "io/config.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace telewalk::trajectory {

DcmTrajectory::Options DcmTrajectory::Options::fromConfig(const io::ConfigTable& t) {
  t.rejectUnknownKeys({"com_height", "gravity", "zmp_offset", "ds_interpolation", "transition_ratio"});
  Options o;
  o.com_height = t.getDouble("com_height", o.com_height, io::Range{0.0, 3.0, true, false});
  // Bounded like the plant's [sim] gravity_mps2: a gravity far beyond any planet's makes omega, and the
  // checks derived from it, fail at other keys.
  o.gravity = t.getDouble("gravity", o.gravity, io::Range{0.0, 30.0, true, false});
  if (t.has("zmp_offset")) {
    const auto z = t.getDoubleArray("zmp_offset", 2, io::Range::between(-0.5, 0.5));
    o.zmp_offset = {z[0], z[1]};
  }
  o.ds_interpolation =
      t.getChoice("ds_interpolation", "cubic", {"cubic", "quintic"}) == "cubic" ? Interpolation::Cubic : Interpolation::Quintic;
  o.transition_ratio = t.getDouble("transition_ratio", o.transition_ratio, io::Range::open(0.0, 1.0));
  return o;
}

double DcmTrajectory::Options::omega() const { return std::sqrt(gravity / com_height); }

DcmTrajectory::DcmTrajectory(const Options& options) : options_(options), omega_(options.omega()) {}

Eigen::Vector2d DcmTrajectory::zmpPoint(Foot foot, const PlanarPose& pose) const {
  return pose.transform({options_.zmp_offset.x(), lateralSign(foot) * options_.zmp_offset.y()});
}

void DcmTrajectory::addExponential(double t0, const Eigen::Vector2d& z, const Eigen::Vector2d& X, double tau) {
  Piece& piece = pieces_.emplace_back();
  piece.t0 = t0;
  piece.exponential = true;
  piece.z = z;
  piece.c = X - z;
  piece.tau = tau;
}

void DcmTrajectory::addPolynomial(double t0, double t1, const Boundary& a, const Boundary& b) {
  Piece& piece = pieces_.emplace_back();
  piece.t0 = t0;
  const double D = t1 - t0;
  auto& c = piece.p;
  for (auto& ci : c) ci.setZero();
  c[0] = a.p;
  c[1] = a.v;
  if (options_.ds_interpolation == Interpolation::Cubic) {
    c[2] = (3.0 * (b.p - a.p) - (2.0 * a.v + b.v) * D) / (D * D);
    c[3] = (2.0 * (a.p - b.p) + (a.v + b.v) * D) / (D * D * D);
  } else {
    const double D2 = D * D, D3 = D2 * D;
    c[2] = 0.5 * a.a;
    c[3] = (20.0 * (b.p - a.p) - (8.0 * b.v + 12.0 * a.v) * D - (3.0 * a.a - b.a) * D2) / (2.0 * D3);
    c[4] = (30.0 * (a.p - b.p) + (14.0 * b.v + 16.0 * a.v) * D + (3.0 * a.a - 2.0 * b.a) * D2) / (2.0 * D3 * D);
    c[5] = (12.0 * (b.p - a.p) - 6.0 * (b.v + a.v) * D - (a.a - b.a) * D2) / (2.0 * D3 * D2);
  }
  // CoM particular solution of x_d + omega x = omega xi: x_p = sum_j (-1/omega)^j xi^(j).
  for (int m = 0; m < 6; ++m) {
    Eigen::Vector2d qm = Eigen::Vector2d::Zero();
    double factor = 1.0;  // (-1/omega)^j (m+j)!/m!
    for (int j = 0; m + j < 6; ++j) {
      qm += factor * c[m + j];
      factor *= -(m + j + 1) / omega_;
    }
    piece.q[m] = qm;
  }
}

Eigen::Vector2d DcmTrajectory::comParticular(const Piece& piece, double t) const {
  if (piece.exponential) return piece.z + 0.5 * piece.c * std::exp(omega_ * (t - piece.tau));
  const double s = t - piece.t0;
  Eigen::Vector2d x = piece.q[5];
  for (int m = 4; m >= 0; --m) x = x * s + piece.q[m];
  return x;
}

void DcmTrajectory::compute(const FootstepPlan& plan, const InitialState& initial) {
  const int n = static_cast<int>(plan.steps.size());
  if (pieces_.capacity() < static_cast<std::size_t>(2 * n + 2)) pieces_.reserve(2 * n + 2);
  pieces_.clear();
  const double w = omega_;

  // ZMP of the stance foot in SS_i (i = 1..n, stored at i-1), and the final mid-feet point.
  auto stanceZmp = [&](int i) {
    const Foot stance = otherFoot(plan.steps[i - 1].foot);
    return zmpPoint(stance, plan.poseAfter(stance, i - 1));
  };
  const Eigen::Vector2d z_end =
      0.5 * (zmpPoint(Foot::Left, plan.poseAfter(Foot::Left, n)) + zmpPoint(Foot::Right, plan.poseAfter(Foot::Right, n)));
  auto dsEnd = [&](int i) { return i < n ? plan.steps[i].t_lift_s : plan.t_end_s; };  // end of DS_i, i >= 1
  auto tau = [&](int i) {
    const double a = plan.steps[i - 1].t_touchdown_s;
    return a + options_.transition_ratio * (dsEnd(i) - a);
  };
  // X_i = xi(tau_i) by the backward recursion from the final rest point (O(n^2) for n steps, no buffer).
  auto X = [&](int i) {
    Eigen::Vector2d x = z_end;
    for (int k = n - 1; k >= i; --k) {
      const Eigen::Vector2d z = stanceZmp(k + 1);
      x = z + std::exp(w * (tau(k) - tau(k + 1))) * (x - z);
    }
    return x;
  };
  auto expBoundary = [&](int i, const Eigen::Vector2d& Xi, double t) {
    const Eigen::Vector2d z = stanceZmp(i);
    const Eigen::Vector2d e = std::exp(w * (t - tau(i))) * (Xi - z);
    return Boundary{z + e, w * e, w * w * e};
  };
  const Boundary rest{z_end, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()};
  const Boundary start{initial.dcm, initial.dcm_velocity, initial.dcm_acceleration};

  if (n == 0) {
    if (plan.t_end_s > plan.t_start_s) addPolynomial(plan.t_start_s, plan.t_end_s, start, rest);
  } else {
    Eigen::Vector2d Xi = X(1);
    addPolynomial(plan.t_start_s, plan.steps[0].t_lift_s, start, expBoundary(1, Xi, plan.steps[0].t_lift_s));
    for (int i = 1; i <= n; ++i) {
      const Footstep& s = plan.steps[i - 1];
      addExponential(s.t_lift_s, stanceZmp(i), Xi, tau(i));
      const Boundary from = expBoundary(i, Xi, s.t_touchdown_s);
      if (i < n) {
        // From the backward recursion again (propagating forwards would amplify rounding by e^(w T)).
        const Eigen::Vector2d Xn = X(i + 1);
        addPolynomial(s.t_touchdown_s, dsEnd(i), from, expBoundary(i + 1, Xn, dsEnd(i)));
        Xi = Xn;
      } else {
        addPolynomial(s.t_touchdown_s, plan.t_end_s, from, rest);
      }
    }
  }
  addPolynomial(plan.t_end_s, plan.t_end_s + 1.0, rest, rest);  // standing: constant

  // CoM homogeneous terms, piece by piece from the initial CoM.
  Eigen::Vector2d x = initial.com;
  for (std::size_t k = 0; k < pieces_.size(); ++k) {
    Piece& piece = pieces_[k];
    piece.d = x - comParticular(piece, piece.t0);
    if (k + 1 < pieces_.size()) {
      const double t1 = pieces_[k + 1].t0;
      x = comParticular(piece, t1) + piece.d * std::exp(-w * (t1 - piece.t0));
    }
  }
}

DcmState DcmTrajectory::evaluatePiece(int i, double t) const {
  const Piece& piece = pieces_[i];
  const double w = omega_;
  DcmState s;
  if (piece.exponential) {
    const Eigen::Vector2d e = std::exp(w * (t - piece.tau)) * piece.c;
    s.dcm = piece.z + e;
    s.dcm_velocity = w * e;
    s.dcm_acceleration = w * w * e;
    s.zmp = piece.z;
    s.zmp_velocity.setZero();
  } else {
    const double u = t - piece.t0;
    const auto& c = piece.p;
    s.dcm = ((((c[5] * u + c[4]) * u + c[3]) * u + c[2]) * u + c[1]) * u + c[0];
    s.dcm_velocity = (((5.0 * c[5] * u + 4.0 * c[4]) * u + 3.0 * c[3]) * u + 2.0 * c[2]) * u + c[1];
    s.dcm_acceleration = ((20.0 * c[5] * u + 12.0 * c[4]) * u + 6.0 * c[3]) * u + 2.0 * c[2];
    s.zmp = s.dcm - s.dcm_velocity / w;
    s.zmp_velocity = s.dcm_velocity - s.dcm_acceleration / w;
  }
  s.com = comParticular(piece, t) + piece.d * std::exp(-w * (t - piece.t0));
  s.com_velocity = w * (s.dcm - s.com);
  s.com_acceleration = w * (s.dcm_velocity - s.com_velocity);
  return s;
}

DcmState DcmTrajectory::evaluate(double t) const {
  auto it = std::upper_bound(pieces_.begin(), pieces_.end(), t, [](double v, const Piece& p) { return v < p.t0; });
  int i = static_cast<int>(it - pieces_.begin()) - 1;
  if (i < 0) {
    i = 0;
    t = pieces_.front().t0;
  }
  return evaluatePiece(i, t);
}

}  // namespace telewalk::trajectory
