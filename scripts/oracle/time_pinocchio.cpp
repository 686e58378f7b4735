// Native pinocchio timings of forward kinematics and the Jacobian, for the side-by-side
// ratio with trajeto-kin's criterion benches without Python in between (time_peer.py times
// the same calls through pinocchio's Python bindings, whose call overhead is in its figures).
//
// The models are built from the DH tables exactly as time_peer.py builds them: joint k turns
// about z of frame k-1; frame k = frame k-1 · rotz(q) · tz(d) · tx(a) · rotx(α); the flange
// is an operational frame on joint 6. Before timing, the flange position at one configuration
// is printed for comparison with `trajeto fk`.
//
// Build and run: scripts/oracle/time_pinocchio.sh (README.md beside this file).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

namespace pin = pinocchio;

struct Robot {
  const char* name;
  double d[6], a[6], alpha_deg[6], lo_deg[6], hi_deg[6];
};

const Robot ROBOTS[] = {
    {"manutec-r3",
     {665.0, 0.0, 0.0, 730.0, 0.0, 100.0},
     {0.0, 500.0, 0.0, 0.0, 0.0, 0.0},
     {-90.0, 0.0, 90.0, -90.0, 90.0, 0.0},
     {-165.0, -20.0, -135.0, -190.0, -120.0, -265.0},
     {200.5, 190.0, 135.0, 190.0, 120.0, 265.0}},
    {"kraft",
     {352.43, 0.0, 0.0, 0.0, 48.06, 48.06},
     {0.0, 532.65, 264.32, 132.16, 0.0, 0.0},
     {90.0, 0.0, 0.0, -90.0, 90.0, 0.0},
     {-90.0, 0.0, -130.0, -42.0, -52.5, -90.0},
     {90.0, 120.0, -20.0, 58.0, 52.5, 90.0}},
};

// Nanoseconds per call of `call(q)`, cycling `qs`: the median and the fastest of 21 runs of
// 200 000 calls (on a busy machine the fastest run is the least disturbed).
struct Timing {
  double median_ns, min_ns;
};

template <class F>
Timing per_call(const std::vector<Eigen::VectorXd>& qs, F call) {
  const int calls = 200000;
  std::vector<double> runs;
  for (int repeat = 0; repeat < 21; ++repeat) {
    auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < calls; ++i) call(qs[i & 255]);
    std::chrono::duration<double, std::nano> took = std::chrono::steady_clock::now() - start;
    runs.push_back(took.count() / calls);
  }
  std::sort(runs.begin(), runs.end());
  return {runs[runs.size() / 2], runs.front()};
}

int main() {
  std::printf("per call (median, fastest) of 21 runs of 2e5 calls, cycling 256 configurations\n");
  for (const Robot& r : ROBOTS) {
    pin::Model model;
    pin::JointIndex parent = 0;
    pin::SE3 placement = pin::SE3::Identity();
    for (int k = 0; k < 6; ++k) {
      parent = model.addJoint(parent, pin::JointModelRZ(), placement, "j" + std::to_string(k + 1));
      const double al = r.alpha_deg[k] * M_PI / 180.0;
      Eigen::Matrix3d rx;
      rx << 1, 0, 0, 0, std::cos(al), -std::sin(al), 0, std::sin(al), std::cos(al);
      placement = pin::SE3(rx, Eigen::Vector3d(r.a[k], 0.0, r.d[k]));
    }
    const pin::FrameIndex flange =
        model.addFrame(pin::Frame("flange", parent, 0, placement, pin::FrameType::OP_FRAME));
    pin::Data data(model);

    std::mt19937_64 rng(1);
    std::vector<Eigen::VectorXd> qs(256, Eigen::VectorXd(6));
    for (auto& q : qs)
      for (int j = 0; j < 6; ++j)
        q[j] = std::uniform_real_distribution<double>(r.lo_deg[j], r.hi_deg[j])(rng) * M_PI / 180.0;

    // The check: q = (0, 90, 0, 0, 0, 0) for the Manutec (Table 4.5: 830, 0, 165), home for
    // the Kraft (0, 60, -100, 40, 0, 0).
    Eigen::VectorXd check(6);
    if (r.name[0] == 'm') check << 0, 90, 0, 0, 0, 0;
    else check << 0, 60, -100, 40, 0, 0;
    check *= M_PI / 180.0;
    pin::forwardKinematics(model, data, check);
    const auto& p = pin::updateFramePlacement(model, data, flange).translation();
    std::printf("  %-11s flange at (%.3f, %.3f, %.3f) mm\n", r.name, p.x(), p.y(), p.z());

    double sink = 0.0;
    const Timing fk = per_call(qs, [&](const Eigen::VectorXd& q) {
      pin::forwardKinematics(model, data, q);
      sink += pin::updateFramePlacement(model, data, flange).translation().x();
    });
    pin::Data::Matrix6x jacobian = pin::Data::Matrix6x::Zero(6, model.nv);
    const Timing jac = per_call(qs, [&](const Eigen::VectorXd& q) {
      pin::computeFrameJacobian(model, data, q, flange, pin::LOCAL_WORLD_ALIGNED, jacobian);
      sink += jacobian(0, 0);
    });
    // `sink` keeps the calls from being optimised away.
    std::printf("  %-11s forwardKinematics+frame %7.1f ns (fastest %7.1f)   computeFrameJacobian %7.1f ns (fastest %7.1f)%s\n",
                r.name, fk.median_ns, fk.min_ns, jac.median_ns, jac.min_ns, sink == 0.123 ? " " : "");
  }
  return 0;
}
