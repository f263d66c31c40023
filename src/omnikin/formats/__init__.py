"""What omnikin reads from and writes to files, checked field by field.

* :mod:`~omnikin.formats.schema` — the field paths and checks every file reader uses
  (``robot.yaml: wheels[2].radius = -0.05: must be > 0``);
* :mod:`~omnikin.formats.plausibility` — warnings for values that are valid but unlikely (units);
* :mod:`~omnikin.formats.robot_file` — robot files in (:func:`~omnikin.load_robot`);
* :mod:`~omnikin.formats.robot_yaml` — robot files out (a :class:`~omnikin.Robot` as YAML);
* :mod:`~omnikin.formats.scenario` — scenario files (:func:`~omnikin.load_scenario`);
* :mod:`~omnikin.formats.planning_targets` — planned targets (waypoints, recorded paths) of a
  scenario file;
* :mod:`~omnikin.formats.logs` — robot logs (wheel angles or counts, ground truth, gyro) in and
  out as omnikin's log CSV; :mod:`~omnikin.formats.log_convert` — the converters from what
  robots record (``omnikin log convert --from ...``).

Importing this package loads none of them.
"""
