"""The ``info`` table of a model: derived gear-pair and bearing data at the nominal operating point."""

from __future__ import annotations

import math

from .model import ModelError
from .parts import GearboxParts, solve_statics
from .parts.frame import model_frame
from .parts.gearing import static_face_load


def info_table(parts: GearboxParts) -> dict:
    """Derived data of every gear pair and bearing, in SI units with the unit in each key.

    Gear pairs: working centre distance and pressure angle, contact ratios, ISO 6336-1 stiffness,
    mean mesh stiffness and STE peak-to-peak of the table at the nominal load, mesh frequency at the
    nominal speed. Bearings: static load at the nominal torque and the radial, axial and tilt
    tangent stiffness there.
    """
    m = parts.model
    rpm = m.drive.speed_rpm
    out: dict = {
        "model": m.meta.name,
        "model_sha256": m.sha256,
        "nominal_input_speed_rpm": rpm,
        "nominal_output_torque_Nm": parts.output_torque,
        "input_torque_Nm": parts.input_torque,
        "shaft_speed_ratios": {k: v for k, v in parts.ratios.items()},
        "overall_ratio": abs(1.0 / parts.ratios[m.load.shaft]) if parts.ratios[m.load.shaft] else math.inf,
        "gear_pairs": {},
        "bearings": {},
        "warnings": list(parts.warnings),
    }
    for p in parts.pairs:
        g = p.geometry
        entry = {
            "kind": p.pair.kind,
            "teeth": [p.z_driving, p.z_driven],
            "nominal_line_of_action_force_N": p.nominal_force,
            "mesh_frequency_Hz": parts.mesh_frequency(p.name, rpm),
            "mesh_order_of_input": parts.mesh_order(p.name),
            "table_mean_mesh_stiffness_N_per_m": p.mesh_stiffness(),
            "table_ste_peak_to_peak_m": p.ste_peak_to_peak(),
            "table_source": p.table.provenance.get("method", ""),
        }
        if g is not None:
            entry.update(
                {
                    "working_centre_distance_m": g.a_w,
                    "reference_centre_distance_m": g.a,
                    "working_transverse_pressure_angle_deg": math.degrees(g.alpha_wt),
                    "transverse_contact_ratio": g.eps_alpha,
                    "overlap_ratio": g.eps_beta,
                    "total_contact_ratio": g.eps_gamma,
                    "base_pitch_m": g.p_bt,
                    "length_of_path_of_contact_m": g.g_alpha,
                    "tip_diameters_m": [g.d_a1, g.d_a2],
                    "root_diameters_m": [g.d_f1, g.d_f2],
                    "basic_rack": {
                        "addendum_h_aP_m": p.pair.rack.addendum * g.m_n,
                        "dedendum_h_fP_m": g.h_fP,
                        "root_radius_rho_fP_m": g.rho_fP,
                        "in_normal_modules": [p.pair.rack.addendum, g.h_fP / g.m_n, g.rho_fP / g.m_n],
                    },
                    "iso6336_line_load_N_per_m": p.iso_line_load,
                    "iso6336_theoretical_single_stiffness_N_per_mm_um": p.iso.c_th_prime / 1e9,
                    "iso6336_single_stiffness_N_per_mm_um": p.iso.c_prime / 1e9,
                    "iso6336_mesh_stiffness_c_gamma_alpha_N_per_mm_um": p.iso.c_gamma_alpha / 1e9,
                    "iso6336_mesh_stiffness_total_N_per_m": p.iso.mesh_total,
                }
            )
        out["gear_pairs"][p.name] = entry
    try:
        statics = solve_statics(parts)
    except ModelError:
        raise  # a bad file the model names (e.g. a stiffness map) is the user's to fix, as `run` says
    except ValueError as exc:
        out["warnings"].append(f"bearing static loads: {exc}")
        return out
    frame = model_frame(m)
    for p in parts.pairs:
        if p.slices > 1:
            rot = tuple(statics.shafts[sh][3:6] for sh in (p.driving_shaft, p.driven_shaft))
            face = static_face_load(m, parts.ratios, frame, p, rot)
            out["gear_pairs"][p.name].update(
                {
                    "slices": p.slices,
                    "static_misalignment_m": face.misalignment,
                    "static_K_Hbeta": face.k_h_beta,
                    "static_load_centre_m": face.load_centre,
                }
            )
    for name, s in statics.bearings.items():
        out["bearings"][name] = {
            "type": m.bearing(name).type,
            "static_radial_load_N": s.radial_load,
            "static_axial_load_N": s.axial_load,
            "radial_stiffness_N_per_m": s.radial_stiffness,
            "axial_stiffness_N_per_m": s.axial_stiffness,
            "tilt_stiffness_Nm_per_rad": s.tilt_stiffness,
            "static_displacement_m": list(map(float, s.displacement[:3])),
        }
    return out


def info_text(table: dict) -> str:
    """Human-readable rendering of :func:`info_table`."""
    lines = [
        f"model {table['model']}  (sha256 {table['model_sha256'][:12]})",
        f"nominal: {table['nominal_input_speed_rpm']:g} rpm in, {table['nominal_output_torque_Nm']:g} N m out "
        f"({table['input_torque_Nm']:.2f} N m in), overall ratio {table['overall_ratio']:.4f}",
        "",
        "gear pairs",
    ]
    for name, e in table["gear_pairs"].items():
        lines.append(f"  {name}: {e['teeth'][0]}/{e['teeth'][1]} teeth ({e['kind']})")
        if "working_centre_distance_m" in e:
            lines += [
                f"    working centre distance     {e['working_centre_distance_m'] * 1e3:10.4f} mm"
                f"   (reference {e['reference_centre_distance_m'] * 1e3:.4f} mm)",
                f"    working pressure angle      {e['working_transverse_pressure_angle_deg']:10.4f} deg (transverse)",
                f"    contact ratios              eps_alpha {e['transverse_contact_ratio']:.4f}  eps_beta "
                f"{e['overlap_ratio']:.4f}  eps_gamma {e['total_contact_ratio']:.4f}",
                f"    basic rack                  h_aP {e['basic_rack']['in_normal_modules'][0]:g}  h_fP "
                f"{e['basic_rack']['in_normal_modules'][1]:g}  rho_fP {e['basic_rack']['in_normal_modules'][2]:g} "
                f"(x m_n)",
                f"    ISO 6336-1 c'               {e['iso6336_single_stiffness_N_per_mm_um']:10.3f} N/(mm um)",
                "    ISO 6336-1 c_gamma_alpha    "
                f"{e['iso6336_mesh_stiffness_c_gamma_alpha_N_per_mm_um']:10.3f} N/(mm um)"
                f"  = {e['iso6336_mesh_stiffness_total_N_per_m'] / 1e6:.1f} N/um over the face",
            ]
        lines += [
            f"    table mean mesh stiffness   {e['table_mean_mesh_stiffness_N_per_m'] / 1e6:10.1f} N/um at "
            f"{e['nominal_line_of_action_force_N']:.0f} N",
            f"    table STE peak-to-peak      {e['table_ste_peak_to_peak_m'] * 1e6:10.3f} um",
            f"    mesh frequency              {e['mesh_frequency_Hz']:10.2f} Hz (order {e['mesh_order_of_input']:.4g})",
        ]
        if "static_K_Hbeta" in e:
            lines.append(
                f"    face load (static, {e['slices']} slices) K_Hbeta {e['static_K_Hbeta']:.3f}, misalignment "
                f"{e['static_misalignment_m'] * 1e6:.2f} um over the face, load centre "
                f"{e['static_load_centre_m'] * 1e3:+.2f} mm"
            )
    if table["bearings"]:
        lines += [
            "",
            "bearings (static load at the nominal torque)",
            f"  {'name':<20} {'type':<22} {'F_r [N]':>9} {'F_a [N]':>9} {'k_r [N/um]':>11} {'k_a [N/um]':>11}"
            f" {'k_tilt [N m/mrad]':>17}",
        ]
        for name, b in table["bearings"].items():
            lines.append(
                f"  {name:<20} {b['type']:<22} {b['static_radial_load_N']:9.1f} {b['static_axial_load_N']:9.1f}"
                f" {b['radial_stiffness_N_per_m'] / 1e6:11.2f} {b['axial_stiffness_N_per_m'] / 1e6:11.2f}"
                f" {b['tilt_stiffness_Nm_per_rad'] / 1e3:17.3f}"
            )
    if table["warnings"]:
        lines += ["", "warnings"] + [f"  {w}" for w in table["warnings"]]
    return "\n".join(lines)
