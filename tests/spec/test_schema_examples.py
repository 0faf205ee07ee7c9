#!/usr/bin/env python3
# schema/job-spec-v1.schema.json is a valid draft 2020-12 schema, every
# example in schema/examples satisfies it, and it rejects the kinds of
# mistake the parser rejects (those a schema can express).  Skips (77)
# when the python3 jsonschema module is not installed.
#
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
#
# usage: test_schema_examples.py SCHEMA_DIR
import glob
import json
import os
import sys

try:
    import jsonschema
except ImportError:
    print("python3 jsonschema is not installed: skipped")
    sys.exit(77)

schema_dir = sys.argv[1]
with open(os.path.join(schema_dir, "job-spec-v1.schema.json")) as f:
    schema = json.load(f)
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)

failures = []
examples = sorted(glob.glob(os.path.join(schema_dir, "examples", "*.json")))
if len(examples) < 7:
    failures.append("expected at least 7 examples, found %d" % len(examples))
for path in examples:
    with open(path) as f:
        errors = [e.message for e in v.iter_errors(json.load(f))]
    if errors:
        failures.append("%s: %s" % (os.path.basename(path), errors))

base = {"chain": {"n": 38}, "t_end_us": 100}
invalid = [
    {"t_end_us": 100},
    {"chain": {}, "t_end_us": 100},
    {"chain": {"n": 38}},
    {"chain": {"n": 0}, "t_end_us": 100},
    {"chain": {"n": 100001}, "t_end_us": 100},
    {"chain": {"n": 38.5}, "t_end_us": 100},
    {"chain": {"n": 38, "colour": "red"}, "t_end_us": 100},
    dict(base, colour="red"),
    dict(base, t_end_us="100"),
    dict(base, t_end_us=0),
    dict(base, dt_us=0.01, tolerance=1e-8),
    dict(base, tolerance=0.5),
    dict(base, contact_exponent=1),
    dict(base, kicks=[]),
    dict(base, kicks=[{"grain": 0, "velocity_mm_us": 1e-4}]),
    dict(base, kicks=[{"grain": 1}]),
    dict(base, chain={"n": 38, "material": "steel"}),
    dict(base, chain={"n": 38, "material": {"youngs_modulus_gpa": 1,
                                            "poisson_ratio": 0.7,
                                            "density_mg_mm3": 1}}),
    dict(base, walls={"left": {"material": "pyrex", "d_prefactor": 1}}),
    dict(base, walls={"left": {"absent": False}}),
    dict(base, walls={"left": {"d_prefactor": -1}}),
    dict(base, record={"every_us": 0}),
    dict(base, record={"grain_velocities": [19, 19]}),
    dict(base, record={"late_fraction": 1.5}),
    dict(base, analyses=["fourier"]),
    dict(base, analyses=["dct", "dct"]),
    dict(base, analysis_options={"histogram_bins": 2}),
    [base],
]
for spec in invalid:
    if v.is_valid(spec):
        failures.append("schema accepts an invalid spec: %s" % json.dumps(spec))

for f in failures:
    print("FAIL:", f)
print("%d examples valid, %d invalid specs rejected, %d failures"
      % (len(examples), len(invalid), len(failures)))
sys.exit(1 if failures else 0)
