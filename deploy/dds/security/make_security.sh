#!/usr/bin/env bash
# DDS Security material and profiles of a trajswarm deployment (docs/deploy.md, "DDS Security").
#
#   make_security.sh init DIR
#       A new security directory: an identity CA and a permissions CA (ECDSA P-256, 10 years),
#       an empty certificate revocation list, and governance.p7s (deploy/dds/security/
#       governance.xml signed by the permissions CA).
#   make_security.sh issue DIR ROLE NAME [--days N]
#       A key and a certificate (subject O=trajswarm, OU=ROLE, CN=NAME) signed by the identity
#       CA in DIR/NAME/, and permissions.p7s re-signed with a grant for every subject issued and
#       not revoked. ROLE is coordinator (publishes plan_status, problem, candidate_batch,
#       progress, best_trajectory), worker (evaluation_batch, worker_status), client
#       (plan_request, cancel_request) or discovery (a Discovery Server: no topic). A grant is
#       valid N days (default 365).
#   make_security.sh revoke DIR NAME
#       Revokes NAME's certificate in the CRL (DIR/identity_crl.pem) and re-signs permissions.p7s
#       without its grant. Copy both files to every host: participants read them at start-up.
#   make_security.sh profile DIR NAME loopback > secure-loopback.xml
#   make_security.sh profile DIR NAME lan SERVER_IP SERVER_PORT LOCAL_IP --server-prefix P > secure-lan.xml
#   make_security.sh profile DIR NAME lan-server SERVER_IP SERVER_PORT > secure-discovery.xml
#   make_security.sh profile DIR NAME lan-peers LOCAL_IP PEER_IP [PEER_IP ...] > secure-lan.xml
#       NAME's Fast DDS profile: deploy/dds/loopback.xml, or make_lan_profile.sh's LAN client,
#       Discovery Server or named-peers profile, with the security plugins (PKI-DH, Access-Permissions,
#       AES-GCM-GMAC) and the absolute paths of NAME's files. Give it to trajswarm coordinator,
#       worker, plan, watch, cancel with --profile (or TRAJSWARM_DDS_PROFILE); the Discovery
#       Server one to `fastdds discovery -x trajswarm_discovery_server@FILE`. With DDS Security
#       the server's GUID prefix is derived from its certificate: start it first and give the
#       "Server GUID prefix" it prints as P (the same for every start with that certificate).
#       With Debian 12's Fast DDS 2.9.1 only lan-peers works across hosts: through a Discovery
#       Server the secure endpoint discovery never completes (docs/deploy.md).
#   make_security.sh demo DIR
#       init, then issue coordinator, worker and client (one certificate per role, NAME = ROLE)
#       and write DIR/ROLE/loopback.xml for each: a one-host secure set-up (tests, benchmarks).
#
# Private keys are written mode 600 and never leave DIR; keep the CA keys (DIR/ca/*.key) off the
# hosts that run trajswarm.
set -euo pipefail

here="$(dirname "$(readlink -f "$0")")"
deploy_dds="$(dirname "$here")"

usage() {
    sed -n '2,33p' "$0" | sed 's/^# \{0,1\}//' >&2
    exit 64
}

fail() {
    echo "make_security.sh: $*" >&2
    exit 64
}

command -v openssl > /dev/null || fail "openssl is not installed"

quiet() {
    local output
    if ! output="$("$@" 2>&1)"; then
        echo "$output" >&2
        fail "failed: $*"
    fi
}

check_name() {
    [[ "$1" =~ ^[A-Za-z0-9][A-Za-z0-9._-]{0,62}$ ]] ||
        fail "NAME '$1' must be 1-63 characters of letters, digits, '.', '_' and '-'"
}

require_dir() {
    [ -f "$1/ca/identity_ca.pem" ] && [ -f "$1/ca/permissions_ca.pem" ] ||
        fail "'$1' is not a security directory (run: make_security.sh init $1)"
}

# Whether NAME has a grant (issued and not revoked).
is_live() {
    awk -v name="$2" '$2 == name { found = 1 } END { exit !found }' "$1/subjects"
}

# The topics each role may publish and subscribe to (common/dds topics.hpp, docs/protocol.md).
role_topics() {
    local role="$1" direction="$2"
    case "$role/$direction" in
    coordinator/publish) echo plan_status problem candidate_batch progress best_trajectory ;;
    coordinator/subscribe) echo plan_request cancel_request evaluation_batch worker_status ;;
    worker/publish) echo evaluation_batch worker_status ;;
    worker/subscribe) echo candidate_batch problem ;;
    client/publish) echo plan_request cancel_request ;;
    client/subscribe) echo plan_status progress best_trajectory ;;
    discovery/*) echo ;;
    *) fail "unknown ROLE '$role' (coordinator, worker, client or discovery)" ;;
    esac
}

# One <publish> or <subscribe> criterion; every partition ('*': the worker partitions of
# CandidateBatch as well as the default one).
criterion() {
    local role="$1" direction="$2" topics
    topics="$(role_topics "$role" "$direction")"
    [ -n "$topics" ] || return 0
    echo "                <$direction>"
    echo "                    <topics>"
    local topic
    for topic in $topics; do
        echo "                        <topic>trajswarm/$topic</topic>"
    done
    echo "                    </topics>"
    echo "                    <partitions>"
    echo "                        <partition>*</partition>"
    echo "                    </partitions>"
    echo "                </$direction>"
}

# The subject exactly as OpenSSL prints it in RFC 2253 order, the form Fast DDS compares.
subject_of() {
    openssl x509 -in "$1" -noout -subject -nameopt RFC2253 | sed 's/^subject=//'
}

# Rewrites DIR/permissions.xml from DIR/subjects (one "ROLE NAME NOT_AFTER" line per live
# certificate) and signs it into DIR/permissions.p7s.
sign_permissions() {
    local dir="$1" role name not_after subject
    {
        echo '<?xml version="1.0" encoding="UTF-8"?>'
        echo '<!-- Generated by deploy/dds/security/make_security.sh: one grant per certificate. -->'
        echo '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"'
        echo '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">'
        echo '    <permissions>'
        while read -r role name not_after; do
            [ -n "$name" ] || continue
            subject="$(subject_of "$dir/$name/cert.pem")"
            echo "        <grant name=\"$name\">"
            echo "            <subject_name>$subject</subject_name>"
            echo "            <validity>"
            echo "                <not_before>$(date -u +%Y-%m-%dT%H:%M:%S -d '-1 day')</not_before>"
            echo "                <not_after>$not_after</not_after>"
            echo "            </validity>"
            echo "            <allow_rule>"
            echo "                <domains>"
            echo "                    <id_range>"
            echo "                        <min>0</min>"
            echo "                        <max>232</max>"
            echo "                    </id_range>"
            echo "                </domains>"
            criterion "$role" publish
            criterion "$role" subscribe
            echo "            </allow_rule>"
            echo "            <default>DENY</default>"
            echo "        </grant>"
        done < "$dir/subjects"
        echo '    </permissions>'
        echo '</dds>'
    } > "$dir/permissions.xml.new"
    mv "$dir/permissions.xml.new" "$dir/permissions.xml"
    quiet openssl smime -sign -text -in "$dir/permissions.xml" -out "$dir/permissions.p7s" \
        -signer "$dir/ca/permissions_ca.pem" -inkey "$dir/ca/permissions_ca.key"
}

make_ca() {
    local dir="$1" which="$2" label="$3"
    quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 \
        -out "$dir/ca/${which}_ca.key"
    chmod 600 "$dir/ca/${which}_ca.key"
    quiet openssl req -x509 -new -key "$dir/ca/${which}_ca.key" -sha256 -days 3650 \
        -subj "/O=trajswarm/CN=trajswarm $label CA" -out "$dir/ca/${which}_ca.pem" \
        -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,digitalSignature,keyCertSign,cRLSign"
}

gen_crl() {
    local dir="$1"
    quiet openssl ca -config "$dir/ca/openssl.cnf" -gencrl -crldays 3650 \
        -out "$dir/identity_crl.pem"
}

cmd_init() {
    [ $# -eq 1 ] || usage
    local dir="$1"
    [ ! -e "$dir/ca" ] || fail "'$dir' already holds a CA; use another directory"
    mkdir -p "$dir/ca"
    dir="$(readlink -f "$dir")"
    make_ca "$dir" identity identity
    make_ca "$dir" permissions permissions
    : > "$dir/ca/index.txt"
    echo 1000 > "$dir/ca/crlnumber"
    : > "$dir/subjects"
    # `openssl ca` keeps the database that the CRL is made from.
    cat > "$dir/ca/openssl.cnf" <<EOF
[ ca ]
default_ca = identity_ca
[ identity_ca ]
dir = $dir/ca
database = \$dir/index.txt
new_certs_dir = \$dir
serial = \$dir/serial
crlnumber = \$dir/crlnumber
certificate = \$dir/identity_ca.pem
private_key = \$dir/identity_ca.key
default_md = sha256
default_crl_days = 3650
policy = any_subject
unique_subject = no
copy_extensions = none
x509_extensions = participant
[ any_subject ]
organizationName = supplied
organizationalUnitName = supplied
commonName = supplied
[ participant ]
basicConstraints = critical,CA:FALSE
keyUsage = critical,digitalSignature,keyAgreement
EOF
    openssl rand -hex 8 > "$dir/ca/serial"
    gen_crl "$dir"
    quiet openssl smime -sign -text -in "$here/governance.xml" -out "$dir/governance.p7s" \
        -signer "$dir/ca/permissions_ca.pem" -inkey "$dir/ca/permissions_ca.key"
    echo "make_security.sh: security directory $dir (identity and permissions CAs, CRL, governance)" >&2
}

cmd_issue() {
    [ $# -ge 3 ] || usage
    local dir="$1" role="$2" name="$3" days=365
    shift 3
    while [ $# -gt 0 ]; do
        case "$1" in
        --days)
            [ $# -ge 2 ] && [[ "$2" =~ ^[0-9]{1,5}$ ]] && ((10#$2 >= 1)) ||
                fail "--days needs a number of days (1-99999)"
            days=$((10#$2))
            shift 2
            ;;
        *) fail "unknown option $1" ;;
        esac
    done
    require_dir "$dir"
    dir="$(readlink -f "$dir")"
    role_topics "$role" publish > /dev/null
    check_name "$name"
    [ ! -e "$dir/$name" ] || fail "'$name' was issued already ($dir/$name); revoke it or pick another NAME"
    mkdir -p "$dir/$name"
    quiet openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$dir/$name/key.pem"
    chmod 600 "$dir/$name/key.pem"
    quiet openssl req -new -key "$dir/$name/key.pem" -subj "/O=trajswarm/OU=$role/CN=$name" \
        -out "$dir/$name/request.csr"
    quiet openssl ca -batch -config "$dir/ca/openssl.cnf" -days "$days" -notext \
        -in "$dir/$name/request.csr" -out "$dir/$name/cert.pem"
    rm -f "$dir/$name/request.csr" "$dir/ca/"*.pem.tmp
    echo "$role $name $(date -u +%Y-%m-%dT%H:%M:%S -d "+$days days")" >> "$dir/subjects"
    sign_permissions "$dir"
    echo "make_security.sh: issued $role '$name' ($(subject_of "$dir/$name/cert.pem"))" >&2
}

cmd_revoke() {
    [ $# -eq 2 ] || usage
    local dir="$1" name="$2"
    require_dir "$dir"
    dir="$(readlink -f "$dir")"
    check_name "$name"
    [ -f "$dir/$name/cert.pem" ] || fail "no certificate '$name' in $dir"
    is_live "$dir" "$name" || fail "'$name' is revoked already"
    quiet openssl ca -config "$dir/ca/openssl.cnf" -revoke "$dir/$name/cert.pem"
    gen_crl "$dir"
    awk -v name="$name" '$2 != name' "$dir/subjects" > "$dir/subjects.new"
    mv "$dir/subjects.new" "$dir/subjects"
    sign_permissions "$dir"
    echo "make_security.sh: revoked '$name'; copy $dir/identity_crl.pem and $dir/permissions.p7s to every host and restart its trajswarm processes" >&2
}

# The <propertiesPolicy> block of NAME, indented for a participant's <rtps>.
security_properties() {
    local dir="$1" name="$2"
    local -a properties=(
        dds.sec.auth.plugin builtin.PKI-DH
        dds.sec.auth.builtin.PKI-DH.identity_ca "file://$dir/ca/identity_ca.pem"
        dds.sec.auth.builtin.PKI-DH.identity_certificate "file://$dir/$name/cert.pem"
        dds.sec.auth.builtin.PKI-DH.identity_crl "file://$dir/identity_crl.pem"
        dds.sec.auth.builtin.PKI-DH.private_key "file://$dir/$name/key.pem"
        dds.sec.access.plugin builtin.Access-Permissions
        dds.sec.access.builtin.Access-Permissions.permissions_ca "file://$dir/ca/permissions_ca.pem"
        dds.sec.access.builtin.Access-Permissions.governance "file://$dir/governance.p7s"
        dds.sec.access.builtin.Access-Permissions.permissions "file://$dir/permissions.p7s"
        dds.sec.crypto.plugin builtin.AES-GCM-GMAC)
    echo "            <!-- DDS Security (make_security.sh): participant '$name' of $dir -->"
    echo "            <propertiesPolicy>"
    echo "                <properties>"
    local i
    for ((i = 0; i < ${#properties[@]}; i += 2)); do
        echo "                    <property>"
        echo "                        <name>${properties[i]}</name>"
        echo "                        <value>${properties[i + 1]}</value>"
        echo "                    </property>"
    done
    echo "                </properties>"
    echo "            </propertiesPolicy>"
}

# Copies a profile from stdin, with NAME's security properties after <useBuiltinTransports>.
add_security() {
    local block
    block="$(security_properties "$1" "$2")"
    local line found=0
    while IFS= read -r line; do
        printf '%s\n' "$line"
        if [[ "$line" == *"<useBuiltinTransports>false</useBuiltinTransports>"* ]]; then
            printf '%s\n' "$block"
            found=1
        fi
    done
    [ "$found" = 1 ] || fail "the base profile has no <useBuiltinTransports>false</useBuiltinTransports>"
}

cmd_profile() {
    [ $# -ge 3 ] || usage
    local dir="$1" name="$2" kind="$3"
    shift 3
    require_dir "$dir"
    dir="$(readlink -f "$dir")"
    check_name "$name"
    [ -f "$dir/$name/cert.pem" ] || fail "no certificate '$name' in $dir (make_security.sh issue)"
    is_live "$dir" "$name" || fail "'$name' is revoked"
    case "$kind" in
    loopback)
        [ $# -eq 0 ] || usage
        echo '<?xml version="1.0" encoding="UTF-8"?>'
        echo "<!-- trajswarm SECURE loopback profile of '$name', generated by deploy/dds/security/"
        echo "     make_security.sh from deploy/dds/loopback.xml: the same transports (shared memory and"
        echo "     UDPv4 on 127.0.0.1 only), with DDS Security. -->"
        sed -e '1,/^-->$/d' "$deploy_dds/loopback.xml" | add_security "$dir" "$name"
        ;;
    lan)
        [ $# -eq 5 ] && [ "$4" = --server-prefix ] || usage
        [[ "$5" =~ ^([0-9a-f]{2}\.){11}[0-9a-f]{2}$ ]] ||
            fail "--server-prefix '$5' is not a GUID prefix (12 hex bytes with dots)"
        "$deploy_dds/make_lan_profile.sh" "$1" "$2" "$3" | add_security "$dir" "$name" |
            sed "s/<RemoteServer prefix=\"[0-9a-f.]*\">/<RemoteServer prefix=\"$5\">/"
        ;;
    lan-server)
        [ $# -eq 2 ] || usage
        "$deploy_dds/make_lan_profile.sh" --server "$@" | add_security "$dir" "$name"
        ;;
    lan-peers)
        [ $# -ge 2 ] || usage
        "$deploy_dds/make_lan_profile.sh" --peers "$@" | add_security "$dir" "$name"
        ;;
    *) fail "profile kind '$kind' is not loopback, lan, lan-server or lan-peers" ;;
    esac
}

cmd_demo() {
    [ $# -eq 1 ] || usage
    local dir="$1" role
    cmd_init "$dir"
    dir="$(readlink -f "$dir")"
    for role in coordinator worker client; do
        cmd_issue "$dir" "$role" "$role"
        cmd_profile "$dir" "$role" loopback > "$dir/$role/loopback.xml"
    done
}

[ $# -ge 1 ] || usage
what="$1"
shift
case "$what" in
init) cmd_init "$@" ;;
issue) cmd_issue "$@" ;;
revoke) cmd_revoke "$@" ;;
profile) cmd_profile "$@" ;;
demo) cmd_demo "$@" ;;
-h | --help) usage ;;
*) fail "unknown command '$what'" ;;
esac
