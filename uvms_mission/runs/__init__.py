"""Runs as files.

``results.csv`` and ``summary.json`` written and read back (``results``), the scene drawings
need (``scene``), where a run came from (``provenance``), where runs go and what ``--force`` may
replace (``folders``), run folders found below a directory (``listing``), reading a run folder
back (``reading``) and runs side by side (``compare``). It imports the step loop's results and
below.
"""
