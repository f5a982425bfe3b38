# Source me: puts the venv, ROS 2 and the built workspace on this shell's environment.
#   . scripts/env.sh
. "$(dirname "${BASH_SOURCE[0]}")/lib/common.sh"
erlap_env
