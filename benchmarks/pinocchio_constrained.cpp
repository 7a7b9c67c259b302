// Pinocchio's C++ constraintDynamics per call, on the mechanism and states benchmarks/run.py writes:
//   pinocchio_constrained MODEL_FILE LOOPS_FILE STATES_FILE REPEAT
// prints the seconds per call of constraintDynamics (with its initConstraintDynamics done once).
// MODEL_FILE: as benchmarks/pinocchio_model.hpp reads it. LOOPS_FILE: one loop per line,
// "joint_a  point_a(3)  joint_b  point_b(3)": the two joints' points (in their frames) that
// coincide, a 3-D point constraint (CONTACT_3D, world axes). STATES_FILE: as
// pinocchio_model.hpp reads it, on the constraints. Proximal settings: accuracy 1e-12, mu 1e-12
// (a planar loop written in 3-D has a redundant row, which mu = 0 cannot factor), 20 iterations.
#include "pinocchio_model.hpp"
#include <pinocchio/algorithm/constrained-dynamics.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc != 5) return 2;
    pinocchio::Model model = read_model(argv[1]);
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

    std::vector<Eigen::VectorXd> q, v;
    read_states(argv[3], q, v);
    const int count = int(q.size()), nq = model.nq;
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
