// Pinocchio's C++ per call for a robot on a free-flyer, on the model and states benchmarks/run.py
// writes:
//   pinocchio_floating MODEL_FILE STATES_FILE REPEAT
// prints the seconds per call of crba + nonLinearEffects, of aba (zero torques) and of
// computeCentroidalMap. MODEL_FILE and STATES_FILE: as pinocchio_model.hpp reads them (its first
// joint an F, unit quaternions in q).
#include "pinocchio_model.hpp"
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc != 4) return 2;
    pinocchio::Model model = read_model(argv[1]);
    pinocchio::Data data(model);
    std::vector<Eigen::VectorXd> q, v;
    read_states(argv[2], q, v);
    const int count = int(q.size()), repeat = std::stoi(argv[3]);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);
    double sink = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            pinocchio::crba(model, data, q[s]);
            sink += data.M(0, 0) + pinocchio::nonLinearEffects(model, data, q[s], v[s])[0];
        }
    auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) sink += pinocchio::aba(model, data, q[s], v[s], tau)[0];
    auto t2 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) sink += pinocchio::computeCentroidalMap(model, data, q[s])(0, 0);
    auto t3 = std::chrono::steady_clock::now();
    const double calls = double(repeat) * count;
    auto per = [calls](auto a, auto b) { return std::chrono::duration<double>(b - a).count() / calls; };
    std::printf("%.6e %.6e %.6e %g\n", per(t0, t1), per(t1, t2), per(t2, t3), sink);
    return 0;
}
