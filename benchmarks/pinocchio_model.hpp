// The model file of benchmarks/run.py, read into a Pinocchio model (pinocchio_timing.cpp,
// pinocchio_constrained.cpp, pinocchio_floating.cpp): one joint per line, "R|P|F parent  axis(3)
// R(9, row-major) p(3)  mass  com(3)  I(9)  armature" (revolute or prismatic about the axis in
// joint axes, or a free-flyer; the joint's placement in its parent, the body's inertia about its
// centre of mass in joint axes); a coordinate axis gets Pinocchio's specialized joint (RX, RY, RZ,
// PX, PY, PZ), any other its unaligned one. Gravity -9.81 along z. And the states file: "N nq nv",
// then N lines of q (nq numbers) and v (nv numbers).
#pragma once
#include <pinocchio/multibody.hpp>

#include <fstream>
#include <string>
#include <vector>

inline pinocchio::Model read_model(const char *path) {
    pinocchio::Model model;
    std::ifstream description(path);
    std::string kind;
    std::vector<std::pair<pinocchio::JointIndex, double>> armature;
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
        if (kind == "F")
            id = model.addJoint(parent, pinocchio::JointModelFreeFlyer(), placement, name);
        else if (direction == Eigen::Vector3d::UnitX())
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
        armature.emplace_back(id, rotor);
    }
    for (const auto &[id, rotor] : armature)
        model.armature.segment(model.joints[id].idx_v(), model.joints[id].nv()).setConstant(rotor);
    model.gravity.linear(Eigen::Vector3d(0, 0, -9.81));
    return model;
}

inline void read_states(const char *path, std::vector<Eigen::VectorXd> &q, std::vector<Eigen::VectorXd> &v) {
    std::ifstream states(path);
    int count, nq, nv;
    states >> count >> nq >> nv;
    q.assign(count, Eigen::VectorXd(nq));
    v.assign(count, Eigen::VectorXd(nv));
    for (int s = 0; s < count; ++s) {
        for (int i = 0; i < nq; ++i) states >> q[s][i];
        for (int i = 0; i < nv; ++i) states >> v[s][i];
    }
}
