#!/usr/bin/env bash
# Put ROS 2, the venv and the built workspace on the environment, then run the command.
set -e
. /erlap/scripts/env.sh
exec "$@"
