"""The checks every task type must pass, for a plug-in's own test suite (and ours): see ``checks``.

A sibling of the API: it imports the tasks, the file formats' schema and what they stand on.
"""

from uvms_mission.testing.checks import (
    CHECKS,
    arguments_of,
    check_compiled_matches_python,
    check_declaration_and_schema,
    check_gain_refused,
    check_jacobian,
    check_needs,
    check_packing,
    check_reference,
    check_task_type,
    check_values_refused,
    kinematics,
    random_states,
    rate_of,
)

__all__ = [
    "CHECKS",
    "arguments_of",
    "check_compiled_matches_python",
    "check_declaration_and_schema",
    "check_gain_refused",
    "check_jacobian",
    "check_needs",
    "check_packing",
    "check_reference",
    "check_task_type",
    "check_values_refused",
    "kinematics",
    "random_states",
    "rate_of",
]
