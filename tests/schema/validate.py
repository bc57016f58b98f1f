#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Checks docs/schema/reach-spec.schema.json: every shipped example validates, and the malformed
specs whose fault is structural (a wrong type, an unknown or missing field, a value out of range)
are rejected by the schema as they are by `reach`. Exit code 0 on success."""
import json
import pathlib
import sys

import jsonschema

root = pathlib.Path(__file__).resolve().parents[2]
schema = json.loads((root / "docs/schema/reach-spec.schema.json").read_text())
jsonschema.Draft202012Validator.check_schema(schema)
validator = jsonschema.Draft202012Validator(schema)

failures = 0
examples = sorted((root / "examples").rglob("*.json"))
for path in examples:
    errors = list(validator.iter_errors(json.loads(path.read_text())))
    if errors:
        failures += 1
        print(f"FAIL {path.relative_to(root)}: {errors[0].message} at {list(errors[0].path)}")

# Faults of structure: the schema must reject these too (the rest need the model to be checked).
structural = ["missing_model", "unknown_top_field", "unknown_objective_field", "negative_horizon",
              "horizon_wrong_type", "fractional_horizon", "bad_optimize", "bad_objective_type",
              "unknown_model_type", "probability_above_one", "negative_probability",
              "safety_with_target", "reach_avoid_without_safe", "covering_out_of_range",
              "bad_set_type", "set_field_typo", "transitions_not_array", "solver_unknown_setting",
              "grid_cells_and_step", "grid_zero_cells", "grid_bad_axis_name", "grid_bad_boundary",
              "grid_A_wrong_type", "grid_truncation_out_of_range", "grid_ball_radius",
              "grid_terminal_wrong_field", "grid_output_values", "grid_switching_probability"]
for name in structural:
    spec = json.loads((root / "tests/spec_errors" / f"{name}.json").read_text())
    if validator.is_valid(spec):
        failures += 1
        print(f"FAIL tests/spec_errors/{name}.json: accepted by the schema")

checked = len(examples) + len(structural)
print(f"{checked - failures} passed, {failures} failed")
sys.exit(1 if failures else 0)
