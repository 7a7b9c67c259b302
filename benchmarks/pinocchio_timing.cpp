// Pinocchio's C++ per call, on the model and states benchmarks/run.py writes:
//   pinocchio_timing MODEL_FILE STATES_FILE REPEAT
// prints the seconds per call of crba + computeCoriolisMatrix + computeGeneralizedGravity, of aba,
// of rnea, of computeJointTorqueRegressor, of computeABADerivatives, of computeRNEADerivatives, of
// crba + nonLinearEffects and of computeCentroidalMap (the model may start with a free-flyer).
// MODEL_FILE: as pinocchio_model.hpp reads it.
// STATES_FILE: as pinocchio_model.hpp reads it.
#include "pinocchio_model.hpp"
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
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
    pinocchio::Model model = read_model(argv[1]);
    pinocchio::Data data(model);

    std::vector<Eigen::VectorXd> q, v;
    read_states(argv[2], q, v);
    const int count = int(q.size());
    const int repeat = std::stoi(argv[3]);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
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
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            pinocchio::crba(model, data, q[s]);
            sink += data.M(0, 0) + pinocchio::nonLinearEffects(model, data, q[s], v[s])[0];
        }
    auto t7 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) sink += pinocchio::computeCentroidalMap(model, data, q[s])(0, 0);
    auto t8 = std::chrono::steady_clock::now();
    const double calls = double(repeat) * count;
    auto per = [calls](auto a, auto b) { return std::chrono::duration<double>(b - a).count() / calls; };
    std::printf("%.6e %.6e %.6e %.6e %.6e %.6e %.6e %.6e %g\n", per(t0, t1), per(t1, t2), per(t2, t3), per(t3, t4),
                per(t4, t5), per(t5, t6), per(t6, t7), per(t7, t8), sink);
    return 0;
}
