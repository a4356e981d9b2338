"""The file formats.

Pydantic lives here and above. The mission schema, loading with overrides and located errors,
the work limits and compiling into a plan (``mission``); robot, vehicle-profile and site files;
bounded YAML that keeps node positions; ``pi`` arithmetic; plain names; the shipped examples. It
imports the step loop's plan, the tasks, the models and below.
"""
