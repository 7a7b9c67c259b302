// Pinocchio's C++ per call, on the model and states benchmarks/run.py writes:
//   pinocchio_timing MODEL_FILE STATES_FILE REPEAT
// prints the seconds per call of crba + computeCoriolisMatrix + computeGeneralizedGravity, of aba,
// of rnea, of computeJointTorqueRegressor, of computeABADerivatives and of computeRNEADerivatives.
// MODEL_FILE: one joint per line: "R|P parent  axis(3)  R(9, row-major) p(3)  mass  com(3)  I(9)  armature"
// (revolute or prismatic about the axis in joint axes, the joint's placement in its parent, the
// body's inertia about its centre of mass in joint axes); a coordinate axis gets Pinocchio's
// specialized joint (RX, RY, RZ, PX, PY, PZ), any other its unaligned one.
// STATES_FILE: "N nq", then N lines of q (nq numbers) and qd (nq numbers).
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc != 4) return 2;
    pinocchio::Model model;
    std::ifstream description(argv[1]);
    std::string kind;
    std::vector<double> armature;
    while (description >> kind) {
        int parent;
        double axis[3], R[9], p[3], mass, com[3], I[9], rotor;
        description >> parent;
        for (double &x : axis) description >> x;
        for (double &x : R) description >> x;
        for (double &x : p) description >> x;
        description >> mass;
        for (double &x : com) description >> x;
        for (double &x : I) description >> x;
        description >> rotor;
        Eigen::Matrix3d rotation, tensor;
        rotation << R[0], R[1], R[2], R[3], R[4], R[5], R[6], R[7], R[8];
        tensor << I[0], I[1], I[2], I[3], I[4], I[5], I[6], I[7], I[8];
        pinocchio::SE3 placement(rotation, Eigen::Vector3d(p[0], p[1], p[2]));
        const std::string name = "j" + std::to_string(model.njoints);
        const bool revolute = kind == "R";
        const Eigen::Vector3d direction(axis[0], axis[1], axis[2]);
        pinocchio::JointIndex id;
        if (direction == Eigen::Vector3d::UnitX())
            id = revolute ? model.addJoint(parent, pinocchio::JointModelRX(), placement, name)
                          : model.addJoint(parent, pinocchio::JointModelPX(), placement, name);
        else if (direction == Eigen::Vector3d::UnitY())
            id = revolute ? model.addJoint(parent, pinocchio::JointModelRY(), placement, name)
                          : model.addJoint(parent, pinocchio::JointModelPY(), placement, name);
        else if (direction == Eigen::Vector3d::UnitZ())
            id = revolute ? model.addJoint(parent, pinocchio::JointModelRZ(), placement, name)
                          : model.addJoint(parent, pinocchio::JointModelPZ(), placement, name);
        else
            id = revolute ? model.addJoint(parent, pinocchio::JointModelRevoluteUnaligned(direction), placement, name)
                          : model.addJoint(parent, pinocchio::JointModelPrismaticUnaligned(direction), placement, name);
        model.appendBodyToJoint(id, pinocchio::Inertia(mass, Eigen::Vector3d(com[0], com[1], com[2]), tensor),
                                pinocchio::SE3::Identity());
        armature.push_back(rotor);
    }
    for (int i = 0; i < model.nv; ++i) model.armature[i] = armature[i];
    model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
    pinocchio::Data data(model);

    std::ifstream states(argv[2]);
    int count, nq;
    states >> count >> nq;
    std::vector<Eigen::VectorXd> q(count, Eigen::VectorXd(nq)), v(count, Eigen::VectorXd(nq));
    for (int s = 0; s < count; ++s) {
        for (int i = 0; i < nq; ++i) states >> q[s][i];
        for (int i = 0; i < nq; ++i) states >> v[s][i];
    }
    const int repeat = std::stoi(argv[3]);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(nq);
    double sink = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            pinocchio::crba(model, data, q[s]);
            pinocchio::computeCoriolisMatrix(model, data, q[s], v[s]);
            pinocchio::computeGeneralizedGravity(model, data, q[s]);
            sink += data.M(0, 0) + data.C(0, 0) + data.g[0];
        }
    auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) sink += pinocchio::aba(model, data, q[s], v[s], tau)[0];
    auto t2 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) sink += pinocchio::rnea(model, data, q[s], v[s], v[(s + 1) % count])[0];
    auto t3 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s)
            sink += pinocchio::computeJointTorqueRegressor(model, data, q[s], v[s], v[(s + 1) % count])(0, 0);
    auto t4 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            pinocchio::computeABADerivatives(model, data, q[s], v[s], v[(s + 1) % count]);
            sink += data.ddq_dq(0, 0);
        }
    auto t5 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            pinocchio::computeRNEADerivatives(model, data, q[s], v[s], v[(s + 1) % count]);
            sink += data.dtau_dq(0, 0);
        }
    auto t6 = std::chrono::steady_clock::now();
    const double calls = double(repeat) * count;
    auto per = [calls](auto a, auto b) { return std::chrono::duration<double>(b - a).count() / calls; };
    std::printf("%.6e %.6e %.6e %.6e %.6e %.6e %g\n", per(t0, t1), per(t1, t2), per(t2, t3), per(t3, t4), per(t4, t5),
                per(t5, t6), sink);
    return 0;
}
