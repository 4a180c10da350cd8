"""Render the key-by-key model-format reference (``docs/model-format.md``) from the key declarations of
:mod:`mbs_gearbox.model.gearbox`, through their :mod:`~mbs_gearbox.model.schema` view."""

from __future__ import annotations

from .schema import ROOT, Field, Table

_INTRO = """# Model file format

A gearbox model is one TOML file. Units are SI everywhere (m, kg, s, N, Pa, Hz); angles are
given in degrees in keys that end in `_deg`; speeds in rpm in keys that end in `_rpm`.
Unknown keys, missing required keys, wrong types and out-of-range values are all reported together,
each with its key path (for example `gears[1].teeth`) and the allowed range. Geometric consistency
(centre distance from the profile shifts against the shaft positions, contact ratio, undercut and
interference, bearings that fit their seats) is checked when the model is loaded.
Files the model names (`table.file`, `stiffness_map`, `[housing.fe]`) are relative to the model file and
must lie in its folder tree (symbolic links are followed first), unless the command line allows another
folder with `--allow-path DIR`; an error about such a file names the key and the file, never its content.

This page is generated from the key declarations the loader validates against
(`python -m mbs_gearbox.model.docs`), so it lists exactly what the loader accepts.
Example models: `models/*.toml`.

Types: `float`, `int`, `bool`, `str`; `vec3` (a list of three numbers), `floats`, `ints` and `strs` (lists);
`table` (a sub-table `[...]`), `tables` (an array of tables `[[...]]`), `named_tables` (tables
`[key.<name>]`, one per name) and `map` (an inline table of names to strings, `{{ a = "x", b = "y" }}`).
For a list or a map, "allowed" applies to every entry.

Predefined materials (override or add with `[materials.<name>]`): {materials}.
"""


def _default(f: Field) -> str:
    if f.required:
        return "**required**"
    if f.kind in ("table", "tables", "named_tables"):
        return "-"
    return f"`{f.default!r}`".replace("'", '"')


def _meaning(f: Field) -> str:
    if f.used_when is None:
        return f.doc
    return f"{f.doc} Read only when {f.used_when_text()}."


def _title(f: Field | None, path: str) -> str:
    if f is None:
        return "top level"
    return f"[[{path}]]" if f.kind == "tables" else f"[{path}]"


def _section(table: Table, f: Field | None, out: list[str]) -> None:
    out.append(f"\n## `{_title(f, table.name)}`\n")
    out.append(table.doc + "\n")
    out.append("| key | type | unit | default | allowed | meaning |")
    out.append("|---|---|---|---|---|---|")
    for g in table.fields:
        out.append(f"| `{g.name}` | {g.kind} | {g.unit} | {_default(g)} | {g.range_text()} | {_meaning(g)} |")
    for g in table.fields:
        if g.table is not None:
            _section(g.table, g, out)


def render() -> str:
    """The Markdown reference of every key.

    Examples
    --------
    >>> text = render()
    >>> "| `teeth` | int | - | **required** | >= 1 and <= 1000 |" in text
    True
    """
    materials = ROOT.field("materials").default
    out = [_INTRO.format(materials=", ".join(f"`{k}`" for k in materials))]
    _section(ROOT, None, out)
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(render(), end="")
