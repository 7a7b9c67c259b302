// Pinocchio's own code generation (CppADCodeGen, pinocchio/codegen/cppadcg-algo.hpp) on the model
// and states benchmarks/run.py writes:
//   pinocchio_codegen MODEL_FILE STATES_FILE REPEAT
// generates and compiles (gcc -O2; Pinocchio's default would be -Ofast) the libraries of
// CodeGenRNEA, CodeGenCRBA and CodeGenABA in the working folder, without their Jacobians, then
// prints the seconds per call of rnea (a = the next state's v, as the other harnesses take it),
// crba and aba (tau = 0), and the seconds generating and compiling took.
// MODEL_FILE and STATES_FILE: as pinocchio_model.hpp reads them.
#include "pinocchio_model.hpp"
#include <pinocchio/codegen/cppadcg-algo.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

// The generators build each function's Jacobian too, by default: not timed here, and the most of
// their compile time.
template <class Generator>
struct Forward : Generator {
    explicit Forward(const pinocchio::Model &model) : Generator(model) { this->build_jacobian = false; }
    const Eigen::VectorXd &result() const { return this->res; }  // (protected in the generators)
};

static double seconds_since(std::chrono::steady_clock::time_point start) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

int main(int argc, char **argv) {
    if (argc != 4) return 2;
    const pinocchio::Model model = read_model(argv[1]);
    std::vector<Eigen::VectorXd> q, v;
    read_states(argv[2], q, v);
    const int count = int(q.size());
    const int repeat = std::stoi(argv[3]);
    const Eigen::VectorXd tau = Eigen::VectorXd::Zero(model.nv);

    auto built = std::chrono::steady_clock::now();
    Forward<pinocchio::CodeGenRNEA<double>> rnea(model);
    Forward<pinocchio::CodeGenCRBA<double>> crba(model);
    Forward<pinocchio::CodeGenABA<double>> aba(model);
    for (auto *generator : std::vector<pinocchio::CodeGenBase<double> *>{&rnea, &crba, &aba}) {
        generator->initLib();
        generator->compileLib("/usr/bin/gcc", "-O2");
        generator->loadLib(false);
    }
    const double build_seconds = seconds_since(built);

    double sink = 0.0;
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            rnea.evalFunction(q[s], v[s], v[(s + 1) % count]);
            sink += rnea.result()[0];
        }
    const double calls = double(repeat) * count;
    const double rnea_time = seconds_since(t0) / calls;
    t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            crba.evalFunction(q[s]);
            sink += crba.M(0, 0);
        }
    const double crba_time = seconds_since(t0) / calls;
    t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < repeat; ++r)
        for (int s = 0; s < count; ++s) {
            aba.evalFunction(q[s], v[s], tau);
            sink += aba.result()[0];
        }
    const double aba_time = seconds_since(t0) / calls;
    std::printf("%.6e %.6e %.6e %.3f %g\n", rnea_time, crba_time, aba_time, build_seconds, sink);
    return 0;
}
