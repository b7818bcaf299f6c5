"""The ``--json`` output of the ``asm`` command: one JSON document per run, and its schema.

With ``--json`` standard output carries exactly one JSON object and nothing else (progress
and notes go to standard error)::

    {"schema_version": 2, "command": "cv", "asm_version": "0.1.0",
     "tables": {"rows": [...], "summary": [...]}, "files": [...]}

Every value is a JSON number, string, boolean or null: no formatted ``"0.38 ± 0.18"``
strings (a mean, its standard deviation and the count are separate fields,
``final_pos_error_cm_mean``, ``final_pos_error_cm_std``, ``n``), counts are integers, the
unit ends the field's name (``_N``, ``_Nm``, ``_cm``, ``_deg``, ``_s``), and a value that is not
a finite number (a run that never finished) is ``null``. :data:`SCHEMAS` holds the JSON
Schema (draft 2020-12) of each command's document; ``tests/test_cli_json_schema.py``
validates every command's output against it. :data:`SCHEMA_VERSION` changes when a field is
renamed or removed (adding a field does not change it).
"""

from __future__ import annotations

import math
from typing import Any

__all__ = [
    "SCHEMAS",
    "SCHEMA_VERSION",
    "document",
    "jsonable",
    "pushing_generalization",
    "pushing_summary",
    "pushing_sweep",
]

#: version of the documents' layout (bumped when a field is renamed or removed; 2: the
#: insertion summary's ``rmse_ratio_to_lwr`` (method / LWR) became
#: ``rmse_ratio_lwr_over_method`` (LWR / method), the direction of every other table)
SCHEMA_VERSION = 2

_NUM = {"type": "number"}
_NUM_OR_NULL = {"type": ["number", "null"]}
_INT = {"type": "integer", "minimum": 0}
_STR = {"type": "string"}
_STR_OR_NULL = {"type": ["string", "null"]}
_BOOL = {"type": "boolean"}


def _rows(
    properties: dict[str, Any],
    *,
    extra: dict[str, Any] | None = None,
    optional: dict[str, Any] | None = None,
) -> dict[str, Any]:
    """JSON Schema of a table: an array of objects with these (required) properties.

    ``optional`` properties may be left out; any other property must match ``extra``
    (none is allowed without it).
    """
    row: dict[str, Any] = {
        "type": "object",
        "required": list(properties),
        "properties": {**properties, **(optional or {})},
        "additionalProperties": extra if extra is not None else False,
    }
    return {"type": "array", "items": row}


_EXECUTION = {
    "method": _STR,
    "depth_cm": _NUM,
    "force_rmse_N": _NUM,
    "force_rmse_vs_lwr_N": _NUM,
    "peak_force_N": _NUM,
    "relative_duration": _NUM_OR_NULL,
    "depth_reached_cm": _NUM,
    "success": _BOOL,
    "protective_stop": _BOOL,
}
_INSERTION_ROW = {
    "robot": _STR,
    "peg": _STR,
    "scheme": _STR,
    **_EXECUTION,
    "reference_gap_N": _NUM,
    "torque_rmse_Nm": _NUM,
    "duration_s": _NUM_OR_NULL,
    "ideal_duration_s": _NUM,
    "stop_reason": _STR_OR_NULL,
    "recording": _STR,
}
_INSERTION_SUMMARY = {
    "robot": _STR,
    "peg": _STR,
    "scheme": _STR,
    "method": _STR,
    "n": _INT,
    "force_rmse_N_mean": _NUM,
    "force_rmse_N_std": _NUM,
    "force_rmse_vs_lwr_N_mean": _NUM,
    "rmse_ratio_lwr_over_method": _NUM,  # LWR / this method (issue 23: one direction)
    "relative_duration_mean": _NUM_OR_NULL,
    "peak_force_N_max": _NUM,
    "successes": _INT,
    "protective_stops": _INT,
    "recording": _STR,
}
#: one recording an import wrote (its task parameters are further numeric fields)
_RECORDING = {"recording": _INT, "n_samples": _INT, "duration_s": _NUM}
_MEAN_STD = {
    f"{m}_{k}": _NUM
    for m in ("final_pos_error_cm", "final_yaw_error_deg", "path_deviation_cm")
    for k in ("mean", "std")
}


def _reproduce_row() -> dict[str, Any]:
    from sim.cli.reproduce import ROW_SCHEMA

    return ROW_SCHEMA


def _document(tables: dict[str, Any], required: list[str]) -> dict[str, Any]:
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "type": "object",
        "required": ["schema_version", "command", "asm_version", "tables", "files"],
        "additionalProperties": False,
        "properties": {
            "schema_version": {"const": SCHEMA_VERSION},
            "command": _STR,
            "asm_version": _STR,
            "out": _STR_OR_NULL,
            "files": {"type": "array", "items": _STR},
            "tables": {
                "type": "object",
                "required": required,
                "properties": tables,
                "additionalProperties": False,
            },
        },
    }


#: JSON Schema of the ``--json`` document of each command
SCHEMAS: dict[str, dict[str, Any]] = {
    "cv": _document(
        {
            # the held-out condition: held_out_cm (a depth), or held_out_<parameter>
            "rows": _rows(
                {"model": _STR, "rmse_N": _NUM_OR_NULL, "error": _STR_OR_NULL},
                extra=_NUM_OR_NULL,  # execution scores may be null where a run failed
                optional={"stop_reason": _STR_OR_NULL},  # --score execution: why not a success
            ),
            "summary": _rows(
                {
                    "model": _STR,
                    "rmse_N_mean": _NUM_OR_NULL,
                    "rmse_torque_Nm_mean": _NUM_OR_NULL,
                    "rmse_mixed_units_mean": _NUM_OR_NULL,
                    "n": _INT,
                    "failed": _INT,
                },
                # --score execution: the successes apart (rmse_N_mean is over them)
                optional={"succeeded": _INT, "rmse_N_mean_failed": _NUM_OR_NULL},
            ),
        },
        ["rows", "summary"],
    ),
    "demo": _document(
        {
            "rows": _rows(_EXECUTION),
            "cv": _rows({"model": _STR, "held_out_rmse_N": _NUM}, extra=_NUM),  # rmse_16cm, ...
        },
        ["rows", "cv"],
    ),
    "dmp-demo": _document(
        {
            "rows": _rows(
                {
                    "movement": _STR,
                    "reproduction_rmse_mm": _NUM,
                    "reproduction_rotation_rmse_deg": _NUM_OR_NULL,
                    "new_goal_error_mm": _NUM,
                    "new_goal_rotation_error_deg": _NUM_OR_NULL,
                    "duration_s": _NUM,
                    "phase_stopped_duration_s": _NUM,
                }
            )
        },
        ["rows"],
    ),
    "import": _document({"rows": _rows(_RECORDING, extra=_NUM)}, ["rows"]),
    "import-bag": _document({"rows": _rows(_RECORDING, extra=_NUM)}, ["rows"]),
    "split": _document({"rows": _rows(_RECORDING, extra=_NUM)}, ["rows"]),
    # asm robot check: one report per arm (sim.cli.robot.check_report; nested gains, lists)
    "robot": _document(
        {
            "robot": {
                "type": "array",
                "items": {
                    "type": "object",
                    "required": ["name", "joint_names", "drive", "admittance", "cartesian"],
                },
            }
        },
        ["robot"],
    ),
    "insertion": _document(
        {
            "rows": _rows(_INSERTION_ROW, extra={"type": ["number", "null"]}),
            "summary": _rows(_INSERTION_SUMMARY, extra={"type": ["number", "null"]}),
        },
        ["rows", "summary"],
    ),
    "reproduce": _document(
        {"rows": {"type": "array", "items": _reproduce_row()}},
        ["rows"],
    ),
    "sensitivity": _document(
        {"rows": _rows({"experiment": _STR}, extra={"type": ["number", "string", "null"]})},
        ["rows"],
    ),
    "pushing": _document(
        {
            "rows": _rows(
                {"condition": _STR, "n": _INT, **_MEAN_STD, "slipped": _INT, "stops": _INT}
            ),
            "generalization": _rows(
                {"model": _STR, "rmse_force_N": _NUM}, extra={"type": "number"}
            ),
            "sweep": _rows(
                {
                    "K1": _NUM,
                    "condition": _STR,
                    "final_pos_error_cm_mean": _NUM,
                    "final_pos_error_cm_std": _NUM,
                    "n": _INT,
                }
            ),
        },
        ["rows", "generalization", "sweep"],
    ),
}


def jsonable(value: Any) -> Any:
    """Return ``value`` with numpy scalars and arrays as Python values, non-finite as None."""
    if isinstance(value, dict):
        return {str(k): jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [jsonable(v) for v in value]
    if hasattr(value, "tolist") and not isinstance(value, (str, bytes)):
        return jsonable(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return str(value)


def document(
    command: str, tables: dict[str, list[dict]], files: list[str], out: str | None = None
) -> dict[str, Any]:
    """Return the ``--json`` document of a run (see :data:`SCHEMAS`).

    Parameters
    ----------
    command : str
        The sub-command, a key of :data:`SCHEMAS`.
    tables : dict of str to list of dict
        The run's tables by name; ``"rows"`` is the main one.
    files : list of str
        Files the run wrote, relative to ``out``.
    out : str, optional
        The output folder.
    """
    from asm import __version__

    return jsonable(
        {
            "schema_version": SCHEMA_VERSION,
            "command": command,
            "asm_version": __version__,
            "out": out,
            "tables": tables,
            "files": files,
        }
    )


# ------------------------------------------------------------------ pushing tables as numbers


def pushing_summary(run_rows: list[dict]) -> list[dict]:
    """Table I as numbers: per condition mean and std (population, as printed) and counts.

    Parameters
    ----------
    run_rows : list of dict
        One row per run (``final_pos_error_m``, ``final_yaw_error_rad``, ``path_deviation_m``,
        ``slipped``, ``stop_reason``), as :func:`sim.pushing.experiment.run_pushing_experiment`
        returns them under ``"rows"``.

    Returns
    -------
    list of dict
        Per condition: ``n`` runs, ``final_pos_error_cm_mean/_std``,
        ``final_yaw_error_deg_mean/_std``, ``path_deviation_cm_mean/_std``, ``slipped`` and
        ``stops`` (integer counts).
    """
    import numpy as np

    out = []
    for name in dict.fromkeys(r["condition"] for r in run_rows):
        rs = [r for r in run_rows if r["condition"] == name]
        row: dict[str, Any] = {"condition": name, "n": len(rs)}
        for src, dst, scale in (
            ("final_pos_error_m", "final_pos_error_cm", 100.0),
            ("final_yaw_error_rad", "final_yaw_error_deg", 180.0 / math.pi),
            ("path_deviation_m", "path_deviation_cm", 100.0),
        ):
            v = np.array([r[src] for r in rs], dtype=float) * scale
            row[f"{dst}_mean"], row[f"{dst}_std"] = float(v.mean()), float(v.std())
        row["slipped"] = int(sum(bool(r["slipped"]) for r in rs))
        row["stops"] = int(sum(bool(r["stop_reason"]) for r in rs))
        out.append(row)
    return out


def _unit(channel: str) -> str:
    return "Nm" if channel.startswith("M") else "N"


def pushing_generalization(rows: list[dict] | None) -> list[dict]:
    """Return the force prediction at wrist angle C, units in the names (``rmse_Fx_N``)."""
    out = []
    for r in rows or []:
        new: dict[str, Any] = {}
        for k, v in r.items():
            ch = k.removeprefix("rmse_")
            new[f"rmse_{ch}_{_unit(ch)}" if k != ch and len(ch) == 2 else k] = v
        out.append(new)
    return out


def pushing_sweep(rows: list[dict] | None, n: int) -> list[dict]:
    """Return the K1 sweep with errors in cm and the number of runs per point."""
    return [
        {
            "K1": r["K1"],
            "condition": r["condition"],
            "final_pos_error_cm_mean": 100.0 * r["mean_error_m"],
            "final_pos_error_cm_std": 100.0 * r["std_error_m"],
            "n": int(n),
        }
        for r in rows or []
    ]
