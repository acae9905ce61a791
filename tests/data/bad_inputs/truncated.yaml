# Bad-input case: truncated: the file ends inside the inertia list.
#
#
schema_version: 1
name: bad_input_base
airframe:
  mass: 4.34
  inertia: [0.082, 0.0845
