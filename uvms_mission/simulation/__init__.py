"""The step loop.

The plan (``plan``), its phases and conditions (``phases``), the plan laid out as arrays and the
run's state (``layout``), the compiled step (``step``), the units a run hands it as function
pointers (``parts``), the driver (``simulate``), the finished run as data (``run_result``), the
mission's record as a run keeps it (``mission_record``) and the live hook (``live``). No file
format is imported here; it imports the tasks, the models and below.
"""
