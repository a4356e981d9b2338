"""``python -m uvms_mission`` runs the CLI."""

from uvms_mission.cli import main

main()
