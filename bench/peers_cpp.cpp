// Peers in C++, built by bench/peers.py with g++ from the pip packages (`pin`, `cmeel-eigen`,
// `mujoco`): Pinocchio's C++ API on robots/ntu_arm/ntu_arm.urdf (FK + frame Jacobian, CRBA,
// RNEA, an SVD-damped velocity step with Eigen's JacobiSVD) and MuJoCo's mj_step on the same arm
// (free, resting on a table, and with the RK4 integrator and no constraints, the ideal engine's
// model). Prints one JSON object of median nanoseconds per call.
//
// usage: peers_cpp <urdf> <mjcf free> <mjcf with table> [seconds per stage]
//
// Timing: batches of ~2 ms, the median batch over `seconds`; the inputs change every call (a
// tiny q offset) so nothing can be hoisted out of the loop. Compiled with the same ISA as our
// Rust benches (x86-64 baseline, -O3), no -march=native.

#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/multibody.hpp>
#include <pinocchio/parsers/urdf.hpp>

#include <Eigen/SVD>

#include <mujoco/mujoco.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

template <class T> inline void keep(T const &value) { asm volatile("" : : "r,m"(value) : "memory"); }

template <class F> double median_ns(double seconds, F &&f) {
  using clk = std::chrono::steady_clock;
  long batch = 1;
  for (;;) {
    auto t = clk::now();
    for (long i = 0; i < batch; ++i) f();
    double s = std::chrono::duration<double>(clk::now() - t).count();
    if (s > 2e-3 || batch > (1L << 24)) break;
    batch *= 2;
  }
  int batches = std::clamp(int(seconds / 2e-3), 5, 400);
  std::vector<double> per;
  per.reserve(batches);
  for (int b = 0; b < batches; ++b) {
    auto t = clk::now();
    for (long i = 0; i < batch; ++i) f();
    per.push_back(std::chrono::duration<double>(clk::now() - t).count() * 1e9 / double(batch));
  }
  std::sort(per.begin(), per.end());
  return per[per.size() / 2];
}

// The arm at rest at q0 (the release pose of `rapier_step_free`), its derived quantities computed.
static void release(const mjModel *m, mjData *d) {
  const double q0[6] = {0.3, -0.5, 0.4, -1.0, -0.7, 0.6};
  mj_resetData(m, d);
  for (int i = 0; i < 6 && i < m->nq; ++i) d->qpos[i] = q0[i];
  mj_forward(m, d);
}

int main(int argc, char **argv) {
  if (argc < 4) {
    std::fprintf(stderr, "usage: %s <urdf> <mjcf free> <mjcf table> [seconds]\n", argv[0]);
    return 2;
  }
  const double seconds = argc > 4 ? std::atof(argv[4]) : 0.5;
  std::printf("{\n");

  // ---------------- Pinocchio ----------------
  pinocchio::Model model;
  pinocchio::urdf::buildModel(argv[1], model);
  pinocchio::Data data(model);
  const auto fid = model.getFrameId("tool");
  Eigen::VectorXd q(model.nq), v(model.nv), a(model.nv);
  q << 0.3, 0.4, 0.5, -0.6, 0.7, 0.8;
  v << 0.5, -0.4, 0.3, 0.2, -0.1, 0.05;
  a << 0.2, 0.1, -0.3, 0.4, 0.0, -0.2;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, model.nv);
  double eps = 0.0;
  auto nudge = [&] {
    eps = eps > 1e-6 ? 0.0 : eps + 1e-9;
    q[0] = 0.3 + eps;
  };

  // FK of every joint and frame placement + the tool-frame Jacobian (world-aligned at the tool)
  double fkj = median_ns(seconds, [&] {
    nudge();
    J.setZero();
    pinocchio::computeJointJacobians(model, data, q);
    pinocchio::updateFramePlacement(model, data, fid);
    pinocchio::getFrameJacobian(model, data, fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    keep(J(0, 0));
  });
  // the one-call variant (forwardKinematics + the frame's Jacobian only)
  double fkj_one = median_ns(seconds, [&] {
    nudge();
    J.setZero();
    pinocchio::computeFrameJacobian(model, data, q, fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    keep(J(0, 0));
  });
  double crba = median_ns(seconds, [&] {
    nudge();
    pinocchio::crba(model, data, q, pinocchio::Convention::WORLD);
    keep(data.M(0, 0));
  });
  double crba_local = median_ns(seconds, [&] {
    nudge();
    pinocchio::crba(model, data, q, pinocchio::Convention::LOCAL);
    keep(data.M(0, 0));
  });
  double rnea = median_ns(seconds, [&] {
    nudge();
    pinocchio::rnea(model, data, q, v, a);
    keep(data.tau[0]);
  });
  // SVD-damped velocity step: FK + J as above, Eigen's JacobiSVD (thin U, V), and
  // q̇ = V diag(σ / (σ² + λ²)) Uᵀ e for a fixed 6D task error e, λ = 0.05
  Eigen::Matrix<double, 6, 1> e;
  e << 0.01, -0.02, 0.015, 0.1, -0.05, 0.02;
  Eigen::VectorXd qd(model.nv);
  const double lambda2 = 0.05 * 0.05;
  double svd_only = 0.0;
  {
    pinocchio::computeFrameJacobian(model, data, q, fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    Eigen::Matrix<double, 6, 6> J6 = J;
    svd_only = median_ns(seconds, [&] {
      J6(0, 0) += 1e-12;
      Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J6, Eigen::ComputeFullU | Eigen::ComputeFullV);
      keep(svd.singularValues()[5]);
    });
  }
  double svd_step = median_ns(seconds, [&] {
    nudge();
    J.setZero();
    pinocchio::computeFrameJacobian(model, data, q, fid, pinocchio::LOCAL_WORLD_ALIGNED, J);
    Eigen::Matrix<double, 6, 6> J6 = J;
    Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>> svd(J6, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const auto &s = svd.singularValues();
    Eigen::Matrix<double, 6, 1> w = svd.matrixU().transpose() * e;
    for (int i = 0; i < 6; ++i) w[i] *= s[i] / (s[i] * s[i] + lambda2);
    qd = svd.matrixV() * w;
    keep(qd[0]);
  });
  std::printf(" \"pinocchio_version\": \"%s\",\n", PINOCCHIO_VERSION);
  std::printf(" \"eigen_version\": \"%d.%d.%d\",\n", EIGEN_WORLD_VERSION, EIGEN_MAJOR_VERSION,
              EIGEN_MINOR_VERSION);
  std::printf(" \"fk_jacobian\": %.1f,\n \"fk_jacobian_one_call\": %.1f,\n", fkj, fkj_one);
  std::printf(" \"mass_matrix\": %.1f,\n \"mass_matrix_local\": %.1f,\n", crba, crba_local);
  std::printf(" \"rnea\": %.1f,\n \"jacobi_svd_6x6\": %.1f,\n \"svd_damped_step\": %.1f,\n", rnea,
              svd_only, svd_step);

  // ---------------- MuJoCo ----------------
  char err[1000] = "";
  const char *paths[2] = {argv[2], argv[3]};
  const char *names[2] = {"mj_step_free", "mj_step_contact"};
  for (int k = 0; k < 2; ++k) {
    mjModel *m = mj_loadXML(paths[k], nullptr, err, sizeof err);
    if (!m) {
      std::printf(" \"%s_error\": \"%s\",\n", names[k], err);
      continue;
    }
    m->opt.timestep = 1e-3;
    mjData *d = mj_makeData(m);
    auto reset = [&] { release(m, d); };
    reset();
    int ncon = 0;
    double t;
    if (k == 0) {
      // free: the arm released at q0, restarted every 200 steps (like rapier_step/free)
      long n = 0;
      t = median_ns(seconds, [&] {
        if (++n % 200 == 0) reset();
        mj_step(m, d);
      });
    } else {
      // resting on the table: let it fall and settle first
      for (int i = 0; i < 1500; ++i) mj_step(m, d);
      ncon = d->ncon;
      t = median_ns(seconds, [&] { mj_step(m, d); });
      ncon = std::max(ncon, d->ncon);
    }
    std::printf(" \"%s\": %.1f,\n \"%s_ncon\": %d,\n", names[k], t, names[k], ncon);
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  // RK4 on the free arm with every constraint off (joint limits, contacts): the model the
  // ideal engine integrates (RK4, 1 ms, no stops), released at q0, restarted every 200 steps
  {
    mjModel *m = mj_loadXML(paths[0], nullptr, err, sizeof err);
    if (!m) {
      std::printf(" \"mj_step_rk4_error\": \"%s\",\n", err);
    } else {
      m->opt.timestep = 1e-3;
      m->opt.integrator = mjINT_RK4;
      m->opt.disableflags |= mjDSBL_CONSTRAINT;
      mjData *d = mj_makeData(m);
      release(m, d);
      long n = 0;
      double t = median_ns(seconds, [&] {
        if (++n % 200 == 0) release(m, d);
        mj_step(m, d);
      });
      std::printf(" \"mj_step_rk4\": %.1f,\n", t);
      mj_deleteData(d);
      mj_deleteModel(m);
    }
  }
  std::printf(" \"mujoco_version\": \"%s\"\n}\n", mj_versionString());
  return 0;
}
