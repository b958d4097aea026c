#!/usr/bin/env bash
# One more hot folder, for one more cutting machine: its own folder, config and profiles,
# served by the template unit flatloft@NAME.service (run as root, after deploy/install.sh):
#
#   deploy/instance.sh laser laser-svg               /srv/flatloft-laser -> pattern.svg only
#   deploy/instance.sh yard shipyard-plate my-burner /srv/flatloft-yard  (my-burner: a profile
#                                                     in /etc/flatloft/profiles/my-burner.toml)
#   deploy/instance.sh --print-unit                  print the template unit and stop
#
# The template unit is flatloft.service with the hot folder and config made per instance
# (/srv/flatloft-%i, /etc/flatloft/%i.toml), so both units keep the same hardening.
set -euo pipefail
cd "$(dirname "$0")/.."

template_unit() {
  sed -e 's|^Description=flatloft hot folder:|Description=flatloft hot folder %i:|' \
      -e 's|/etc/flatloft/flatloft.toml|/etc/flatloft/%i.toml|g' \
      -e 's|/srv/flatloft\b|/srv/flatloft-%i|g' \
      deploy/flatloft.service
}

if [ "${1:-}" = "--print-unit" ]; then
  template_unit
  exit 0
fi
if [ $# -lt 2 ] || ! [[ "$1" =~ ^[a-z0-9][a-z0-9_-]*$ ]]; then
  echo "usage: deploy/instance.sh NAME PROFILE... (NAME: lower-case letters, digits, - and _)" >&2
  exit 2
fi
name=$1
shift
dir=/srv/flatloft-$name
cfg=/etc/flatloft/$name.toml
profiles=$(printf '"%s", ' "$@")
profiles="[${profiles%, }]"

template_unit > /etc/systemd/system/flatloft@.service
if [ ! -e "$cfg" ]; then
  # the sample config with this folder and these profiles; every other key as commented there
  sed -e "s|^dir = .*|dir = \"$dir\"|" -e "s|^profiles = .*|profiles = $profiles|" \
      deploy/flatloft.toml > "$cfg"
fi
# the configuration is checked before the unit is started: a bad profile name fails here
/usr/local/bin/flatloft watch "$dir" --config "$cfg" --check
install -d -m 2775 -o flatloft -g cutting "$dir" "$dir"/{inbox,processing,out,done,failed}
systemctl daemon-reload
systemctl enable --now "flatloft@$name"
systemctl --no-pager status "flatloft@$name" || true
