#!/usr/bin/env bash
# Makes a fleet's PKI for DDS-Security with openssl: a CA, one identity per process (an EC
# prime256v1 key and a certificate signed by the CA), the governance document and one
# permissions document per identity, both signed by the CA (S/MIME). Templates: config/security/.
#
# Usage: scripts/make_fleet_pki.sh DIR (--vehicles 1,2,3 | --mission M.yaml) [--days N] [--force]
#   --vehicles   the vehicle ids to make identities for
#   --mission    the ids of a mission file's vehicles (read with build/bin/fleet_planner)
#   --days       validity of the certificates and permissions (default 3650)
#   --force      make new keys and certificates for identities that exist already
# A DIR that already holds a CA (ca.pem, ca.key) keeps it: run again to add vehicles. The
# documents are signed again every run.
#
# DIR afterwards:
#   ca.pem  ca.key               the fleet's CA (identity and permissions CA); keep ca.key off the vehicles
#   governance.xml governance.p7s
#   NAME/key.pem NAME/cert.pem   for NAME in planner sim recorder fault_tool ground vehicle_<id>...
#   NAME/permissions.xml NAME/permissions.p7s
# A vehicle process's participants (main, and the DDS radio's) share its identity vehicle_<id>;
# ground is the ground station's (scripts/task.sh), the only identity that may task a vehicle.
# Fly with it: scripts/run_mission.sh M.yaml --out RUN --secure DIR (docs/security.md).
set -euo pipefail

ROOT="$(cd "$(dirname "$(readlink -f "$0")")/.." && pwd)"
TEMPLATES="$ROOT/config/security"
BIN="${FLEET_BIN:-$ROOT/build/bin}"
# Installed (ROOT is PREFIX/share/fleet): the programs are in PREFIX/bin.
[ -n "${FLEET_BIN:-}" ] || [ -x "$BIN/fleet_planner" ] || ! [ -x "$ROOT/../../bin/fleet_planner" ] || BIN="$(cd "$ROOT/../../bin" && pwd)"

usage() { sed -n '2,21p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }
die() { echo "make_fleet_pki: $*" >&2; exit 1; }

DIR="" VEHICLES="" MISSION="" DAYS=3650 FORCE=0
while (($#)); do
  case "$1" in
    --vehicles) VEHICLES="${2:-}"; shift 2 ;;
    --mission) MISSION="${2:-}"; shift 2 ;;
    --days) DAYS="${2:-}"; shift 2 ;;
    --force) FORCE=1; shift ;;
    -h|--help) usage ;;
    -*) echo "make_fleet_pki: unknown option $1" >&2; usage ;;
    *) [ -z "$DIR" ] || die "one directory only (got $DIR and $1)"; DIR="$1"; shift ;;
  esac
done
[ -n "$DIR" ] || usage
command -v openssl >/dev/null || die "openssl is not installed"
[[ "$DAYS" =~ ^[1-9][0-9]*$ ]] || die "--days '$DAYS' is not a positive number of days"
if [ -n "$MISSION" ]; then
  [ -z "$VEHICLES" ] || die "give --vehicles or --mission, not both"
  [ -f "$MISSION" ] || die "mission file $MISSION does not exist"
  [ -x "$BIN/fleet_planner" ] || die "$BIN/fleet_planner is missing (build first), or give --vehicles"
  ids="$("$BIN/fleet_planner" --mission "$MISSION" --list-vehicles --log-level error)" || die "invalid mission $MISSION"
else
  [ -n "$VEHICLES" ] || die "--vehicles 1,2,3 or --mission M.yaml is required"
  ids="${VEHICLES//,/ }"
fi
for id in $ids; do
  [[ "$id" =~ ^[1-9][0-9]*$ ]] && ((id <= 65535)) || die "vehicle id '$id' is not in [1, 65535]"
done
for t in governance.xml permissions/planner.xml permissions/sim.xml permissions/recorder.xml \
         permissions/fault_tool.xml permissions/ground.xml permissions/vehicle.xml; do
  [ -f "$TEMPLATES/$t" ] || die "template $TEMPLATES/$t is missing"
done

mkdir -p "$DIR"
DIR="$(cd "$DIR" && pwd)"
umask 077
quiet() {  # runs openssl quietly; on failure shows what it said
  local log
  if ! log="$("$@" 2>&1)"; then echo "$log" >&2; die "failed: $*"; fi
}
EXT="$(mktemp)"
trap 'rm -f "$EXT"' EXIT

# The CA: may sign certificates and the S/MIME documents (openssl smime -verify needs
# digitalSignature besides keyCertSign).
if [ -f "$DIR/ca.pem" ] && [ -f "$DIR/ca.key" ]; then
  echo "make_fleet_pki: keeping the CA in $DIR ($(openssl x509 -in "$DIR/ca.pem" -noout -subject -nameopt RFC2253))"
else
  quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$DIR/ca.key"
  quiet openssl req -x509 -new -key "$DIR/ca.key" -sha256 -days "$DAYS" -subj "/O=fleet/CN=fleet CA" \
    -addext "basicConstraints=critical,CA:true" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$DIR/ca.pem"
  echo "make_fleet_pki: new CA $DIR/ca.pem"
fi
chmod 644 "$DIR/ca.pem"

NOT_BEFORE="$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)"
NOT_AFTER="$(date -u -d "+$DAYS days" +%Y-%m-%dT%H:%M:%S)"
sign() {  # sign IN OUT: S/MIME signature by the CA, the document as clear text
  quiet openssl smime -sign -in "$1" -text -out "$2" -signer "$DIR/ca.pem" -inkey "$DIR/ca.key"
  quiet openssl smime -verify -in "$2" -CAfile "$DIR/ca.pem" -out /dev/null
  chmod 644 "$2"
}

cp "$TEMPLATES/governance.xml" "$DIR/governance.xml"
chmod 644 "$DIR/governance.xml"
sign "$DIR/governance.xml" "$DIR/governance.p7s"

identity() {  # identity NAME TEMPLATE [ID]
  local name="$1" template="$2" id="${3:-}" d="$DIR/$1"
  mkdir -p "$d"
  chmod 755 "$d"
  if ((FORCE)) || ! [ -f "$d/key.pem" ] || ! [ -f "$d/cert.pem" ]; then
    quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$d/key.pem"
    quiet openssl req -new -key "$d/key.pem" -subj "/O=fleet/CN=$name" -out "$d/cert.csr"
    printf 'basicConstraints=critical,CA:false\nkeyUsage=critical,digitalSignature,keyAgreement\n' >"$EXT"
    quiet openssl x509 -req -in "$d/cert.csr" -CA "$DIR/ca.pem" -CAkey "$DIR/ca.key" \
      -set_serial "0x$(openssl rand -hex 8)" -days "$DAYS" -sha256 -extfile "$EXT" -out "$d/cert.pem"
    rm -f "$d/cert.csr"
    chmod 644 "$d/cert.pem"
  fi
  quiet openssl verify -CAfile "$DIR/ca.pem" "$d/cert.pem"
  local subject
  subject="$(openssl x509 -in "$d/cert.pem" -noout -subject -nameopt RFC2253)"
  subject="${subject#subject=}"
  subject="${subject# }"
  sed -e "s|@SUBJECT@|$subject|g" -e "s|@NAME@|$name|g" -e "s|@PARTITION@|$name|g" -e "s|@ID@|$id|g" \
      -e "s|@NOT_BEFORE@|$NOT_BEFORE|g" -e "s|@NOT_AFTER@|$NOT_AFTER|g" \
      "$TEMPLATES/permissions/$template" >"$d/permissions.xml"
  chmod 644 "$d/permissions.xml"
  sign "$d/permissions.xml" "$d/permissions.p7s"
  echo "  $name: $subject"
}

echo "make_fleet_pki: identities in $DIR (valid $DAYS days):"
identity planner planner.xml
identity sim sim.xml
identity recorder recorder.xml
identity fault_tool fault_tool.xml
identity ground ground.xml
for id in $ids; do identity "vehicle_$id" vehicle.xml "$id"; done
