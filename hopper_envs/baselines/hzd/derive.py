"""Symbolic derivation of the RABBIT model (sympy); writes ``_generated.py``.

    python -m baselines.hzd.derive          # regenerate baselines/hzd/_generated.py

The HZD source document's D, C, G, K, V listings are garbled by OCR, so the model is derived
here from the kinematics alone, by Lagrange's equations, and pinned to MuJoCo by
``tests/test_biped.py``.

Coordinates (the MJCF's, ``assets/rabbit/rabbit.xml``): every angle is a rotation about +y,
so a link that points down at absolute angle ``a`` has the direction ``(-sin a, -cos a)`` in
(x, z), and a positive angle moves its far end backwards.

* Extended (floating) model, ``q_e = (x, z, phi, hip1, knee1, hip2, knee2)``: ``(x, z)`` the
  hip, ``phi`` the torso pitch (0 upright, positive leaning forward), hips relative to the
  torso, knees relative to the femur. ``D_e(q_e)`` equals MuJoCo's mass matrix and
  ``D_e q_e_ddot + H_e = B_e u`` its equation of motion in flight.
* Pinned (swing-phase) model of the seed, ``q = (phi, hip_s, knee_s, hip_w, knee_w)`` with
  the stance (``s``) foot pinned at the origin and ``w`` the swing leg: ``D(q) q_ddot +
  C(q, q_dot) q_dot + G(q) = B u``; ``pinned_bias`` returns ``H = C q_dot + G``.

Armature (the gear-reflected rotor inertia) adds ``J_a`` to the kinetic energy of every
relative joint rate, as MuJoCo's ``armature`` does.
"""

from __future__ import annotations

from pathlib import Path

import sympy as sp

#: parameter vector order of every generated function (values: ``baselines.hzd.model``)
PARAMETER_NAMES = ("m_torso", "I_torso", "c_torso", "m_femur", "I_femur", "c_femur",
                   "L_femur", "m_tibia", "I_tibia", "c_tibia", "L_tibia", "armature", "g")

OUT = Path(__file__).resolve().parent / "_generated.py"


def _down(angle):
    return sp.Matrix([-sp.sin(angle), -sp.cos(angle)])


def _links(hip, phi, legs, p):
    """(mass, inertia, COM position, absolute angle) of the five links."""
    links = [(p["m_torso"], p["I_torso"],
              hip + p["c_torso"] * sp.Matrix([sp.sin(phi), sp.cos(phi)]), phi)]
    for hip_angle, knee_angle in legs:
        femur = phi + hip_angle
        tibia = femur + knee_angle
        knee = hip + p["L_femur"] * _down(femur)
        links.append((p["m_femur"], p["I_femur"], hip + p["c_femur"] * _down(femur), femur))
        links.append((p["m_tibia"], p["I_tibia"], knee + p["c_tibia"] * _down(tibia), tibia))
    return links


def _feet(hip, phi, legs, p):
    out = []
    for hip_angle, knee_angle in legs:
        femur = phi + hip_angle
        out.append(hip + p["L_femur"] * _down(femur) + p["L_tibia"] * _down(femur + knee_angle))
    return out


def _lagrange(q, qd, links, relative_rates, p):
    """Mass matrix and bias ``H = C q_dot + G`` from the links' energies."""
    kinetic = 0
    potential = 0
    for mass, inertia, com, angle in links:
        v = com.jacobian(q) * qd
        w = sp.Matrix([angle]).jacobian(q) * qd
        kinetic += mass * (v.T * v)[0] / 2 + inertia * w[0] ** 2 / 2
        potential += mass * p["g"] * com[1]
    for rate in relative_rates:
        kinetic += p["armature"] * rate ** 2 / 2
    kinetic = sp.expand(kinetic)
    mass_matrix = sp.hessian(kinetic, qd).applyfunc(sp.simplify)
    n = len(q)
    d_dot_qd = sp.zeros(n, 1)
    for k in range(n):
        d_dot_qd += mass_matrix.diff(q[k]) * qd * qd[k]
    quadratic = (qd.T * mass_matrix * qd)[0]
    bias = d_dot_qd - sp.Matrix([quadratic]).jacobian(q).T / 2 \
        + sp.Matrix([potential]).jacobian(q).T
    return mass_matrix, bias


def derive() -> dict[str, tuple[list, sp.Matrix]]:
    """Return ``{function name: (argument symbols, expression matrix)}``."""
    p = {name: sp.Symbol(name) for name in PARAMETER_NAMES}
    x, z, phi, h1, k1, h2, k2 = sp.symbols("x z phi hip1 knee1 hip2 knee2")
    rates = sp.symbols("xd zd phid hip1d knee1d hip2d knee2d")
    qe = sp.Matrix([x, z, phi, h1, k1, h2, k2])
    qed = sp.Matrix(rates)
    legs = [(h1, k1), (h2, k2)]
    hip = sp.Matrix([x, z])
    De, He = _lagrange(qe, qed, _links(hip, phi, legs, p), rates[3:], p)

    q = sp.Matrix([phi, h1, k1, h2, k2])
    qd = sp.Matrix(rates[2:])
    foot_s, foot_w = _feet(sp.zeros(2, 1), phi, legs, p)
    pinned_hip = -foot_s  # the stance foot at the origin
    D, H = _lagrange(q, qd, _links(pinned_hip, phi, legs, p), rates[3:], p)
    swing = foot_w - foot_s
    feet = sp.Matrix([*foot_s, *foot_w])  # relative to the hip
    return {
        "extended_mass_matrix": ([qe], De),
        "extended_bias": ([qe, qed], He),
        "pinned_mass_matrix": ([q], D),
        "pinned_bias": ([q, qd], H),
        "feet_from_hip": ([q], feet),
        "feet_jacobian": ([q], feet.jacobian(q)),
        "pinned_hip": ([q], pinned_hip),
        "pinned_hip_jacobian": ([q], pinned_hip.jacobian(q)),
        "pinned_hip_jacobian_dot": ([q, qd], (pinned_hip.jacobian(q) * qd).jacobian(q) * qd),
        "swing_foot": ([q], swing),
        "swing_foot_jacobian": ([q], swing.jacobian(q)),
        "swing_foot_jacobian_dot": ([q, qd], (swing.jacobian(q) * qd).jacobian(q) * qd),
    }


def _code(name: str, args: list, expr: sp.Matrix) -> str:
    from sympy.printing.pycode import PythonCodePrinter

    printer = PythonCodePrinter({"fully_qualified_modules": False})
    params = [sp.Symbol(n) for n in PARAMETER_NAMES]
    replacements, (reduced,) = sp.cse([expr], symbols=sp.numbered_symbols("t"))
    arg_names = ["q", "qd"][:len(args)]
    lines = [f"def {name}({', '.join(arg_names)}, p):",
             f'    """Generated by baselines.hzd.derive; shape {tuple(expr.shape)}."""']
    for arg_name, vector in zip(arg_names, args):
        lines.append(f"    {', '.join(str(s) for s in vector)} = {arg_name}")
    lines.append(f"    {', '.join(str(s) for s in params)} = p")
    for symbol, value in replacements:
        lines.append(f"    {symbol} = {printer.doprint(value)}")
    rows = ", ".join("[" + ", ".join(printer.doprint(v) for v in reduced.row(i)) + "]"
                     for i in range(reduced.rows))
    lines.append(f"    return np.array([{rows}])")
    return "\n".join(lines) + "\n"


def main() -> None:
    functions = derive()
    header = ('"""RABBIT model functions generated by ``python -m baselines.hzd.derive`` '
              '(do not edit)."""\n\n'
              "# flake8: noqa\n"
              "from math import cos, sin\n\nimport numpy as np\n\n"
              f"PARAMETER_NAMES = {PARAMETER_NAMES!r}\n")
    body = "\n\n".join(_code(name, *spec) for name, spec in functions.items())
    OUT.write_text(header + "\n\n" + body)
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
