// Pinocchio's C++ constraintDynamics per call, on the mechanism and states benchmarks/run.py writes:
//   pinocchio_constrained MODEL_FILE LOOPS_FILE STATES_FILE REPEAT
// prints the seconds per call of constraintDynamics (with its initConstraintDynamics done once).
// MODEL_FILE: as benchmarks/pinocchio_timing.cpp reads it. LOOPS_FILE: one loop per line,
// "joint_a  point_a(3)  joint_b  point_b(3)": the two joints' points (in their frames) that
// coincide, a 3-D point constraint (CONTACT_3D, world axes). STATES_FILE: "N nq", then N lines of
// q and qd (nq numbers each), on the constraints. Proximal settings: accuracy 1e-12, mu 1e-12
// (a planar loop written in 3-D has a redundant row, which mu = 0 cannot factor), 20 iterations.
#include <pinocchio/multibody.hpp>
#include <pinocchio/algorithm/constrained-dynamics.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc != 5) return 2;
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

    typedef pinocchio::RigidConstraintModel Loop;
    PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(Loop) loops;
    std::ifstream loop_file(argv[2]);
    int joint_a, joint_b;
    double a[3], b[3];
    while (loop_file >> joint_a >> a[0] >> a[1] >> a[2] >> joint_b >> b[0] >> b[1] >> b[2])
        loops.push_back(Loop(pinocchio::CONTACT_3D, model, joint_a,
                             pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(a[0], a[1], a[2])), joint_b,
                             pinocchio::SE3(Eigen::Matrix3d::Identity(), Eigen::Vector3d(b[0], b[1], b[2])),
                             pinocchio::LOCAL_WORLD_ALIGNED));
    PINOCCHIO_STD_VECTOR_WITH_EIGEN_ALLOCATOR(pinocchio::RigidConstraintData) loop_data;
    for (const Loop &loop : loops) loop_data.push_back(pinocchio::RigidConstraintData(loop));
    pinocchio::initConstraintDynamics(model, data, loops, loop_data);
    pinocchio::ProximalSettings settings(1e-12, 1e-12, 20);

    std::ifstream states(argv[3]);
    int count, nq;
    states >> count >> nq;
    std::vector<Eigen::VectorXd> q(count, Eigen::VectorXd(nq)), v(count, Eigen::VectorXd(nq));
    for (int s = 0; s < count; ++s) {
        for (int i = 0; i < nq; ++i) states >> q[s][i];
        for (int i = 0; i < nq; ++i) states >> v[s][i];
    }
    const int repeat = std::stoi(argv[4]);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(nq);
    double sink = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s)
            sink += pinocchio::constraintDynamics(model, data, q[s], v[s], tau, loops, loop_data, settings)[0];
    auto t1 = std::chrono::steady_clock::now();
    std::printf("%.6e %g\n", std::chrono::duration<double>(t1 - t0).count() / (double(repeat) * count), sink);
    return 0;
}
