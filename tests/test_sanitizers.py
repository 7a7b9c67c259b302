"""The generated C under AddressSanitizer and UndefinedBehaviorSanitizer: every function at many
states, and forward dynamics reporting an indefinite D instead of returning NaN."""

from __future__ import annotations

import subprocess

import pytest

from conftest import SPECS, code_equations_of, require_tool
from generated import C_FLAGS, write_c

HARNESS = r"""
#include <math.h>
#include <stdio.h>
#include "{name}.h"
static unsigned long state = 12345u;
static double uniform(void) {{ state = state * 6364136223846793005ul + 1442695040888963407ul;
                               return (double)(state >> 11) / 9007199254740992.0 * 6.0 - 3.0; }}
int main(void) {{
    double q[{N}_NQ], qd[{N}_NQ], qdd[{N}_NQ], u[{N}_NU + 1], tau[{N}_NQ];
    double D[{N}_NQ * {N}_NQ], C[{N}_NQ * {N}_NQ], G[{N}_NQ], F[{N}_NQ], B[{N}_NQ * {N}_NU + 1];
    {name}_params p;
    {name}_default_params(&p);
    for (int trial = 0; trial < 1000; ++trial) {{
        for (int i = 0; i < {N}_NQ; ++i) {{ q[i] = uniform(); qd[i] = uniform(); qdd[i] = uniform(); }}
        for (int i = 0; i <= {N}_NU; ++i) u[i] = uniform();
        {name}_D(q, &p, D); {name}_C(q, qd, &p, C); {name}_G(q, &p, G); {name}_F(q, qd, &p, F);
        {name}_B(q, &p, B); {name}_inverse_dynamics(q, qd, qdd, &p, tau); {name}_DCG(q, qd, &p, D, C, G);
        if ({name}_forward_dynamics(q, qd, u, &p, qdd) != 0) {{ printf("not positive definite\n"); return 1; }}
        for (int i = 0; i < {N}_NQ; ++i)
            if (!isfinite(qdd[i]) || !isfinite(tau[i]) || !isfinite(G[i]) || !isfinite(F[i])) {{ printf("NaN\n"); return 1; }}
    }}
    {extra}
    printf("ok\n");
    return 0;
}}
"""

# With every mass and inertia zero, D is singular: forward dynamics must say so.
SINGULAR = """
    {params_zero}
    for (int i = 0; i < {N}_NQ; ++i) q[i] = 0.1 * i;
    if ({name}_forward_dynamics(q, qd, u, &p, qdd) != -1) {{ printf("singular D not reported\\n"); return 1; }}
"""


@pytest.mark.parametrize("name", ["two_link_planar", "spherical_pendulum", "scara", "puma560", "belt_drive_flexible"])
def test_generated_c_is_clean_under_sanitizers(name, tmp_path):
    require_tool("gcc")
    eq = code_equations_of(SPECS / f"{name}.yaml")
    write_c(eq, tmp_path)
    masses = [p.symbol.name for p in eq.model.parameters if p.symbol.name[0] in "mIJ"]
    extra = SINGULAR.format(name=name, N=name.upper(),
                            params_zero=" ".join(f"p.{m} = 0.0;" for m in masses)) if name == "two_link_planar" else ""
    (tmp_path / "main.c").write_text(HARNESS.format(name=name, N=name.upper(), extra=extra))
    binary = tmp_path / "checked"
    build = subprocess.run(["gcc", *C_FLAGS, "-g", "-O1", "-fsanitize=address,undefined", "-fno-sanitize-recover=all",
                            "-I", str(tmp_path), str(tmp_path / "main.c"), str(tmp_path / f"{name}.c"),
                            "-o", str(binary), "-lm"], capture_output=True, text=True)
    assert build.returncode == 0, build.stderr
    run = subprocess.run([str(binary)], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.strip() == "ok" and "runtime error" not in run.stderr
