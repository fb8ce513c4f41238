# Two "computers" for tests: network namespaces pb_<tag>_sim and pb_<tag>_onb joined by a veth pair
# (192.168.77.1 <-> 192.168.77.2, the project's own test hosts; nothing else is reachable from them),
# with the multicast route on the veth so LCM (ttl=1) and the user-space CAN bus cross it.
# Usage: source; two_hosts_up TAG; run_on sim|onb CMD...; two_hosts_down TAG
two_hosts_up() {
  local tag="$1"
  NS_SIM="pb_${tag}_sim"; NS_ONB="pb_${tag}_onb"
  ip netns add "$NS_SIM"; ip netns add "$NS_ONB"
  ip link add "vs_$tag" type veth peer name "vo_$tag"
  ip link set "vs_$tag" netns "$NS_SIM"; ip link set "vo_$tag" netns "$NS_ONB"
  ip -n "$NS_SIM" addr add 192.168.77.1/24 dev "vs_$tag"
  ip -n "$NS_ONB" addr add 192.168.77.2/24 dev "vo_$tag"
  for ns in "$NS_SIM" "$NS_ONB"; do
    ip -n "$ns" link set lo up
  done
  ip -n "$NS_SIM" link set "vs_$tag" up multicast on
  ip -n "$NS_ONB" link set "vo_$tag" up multicast on
  ip -n "$NS_SIM" route add 239.0.0.0/8 dev "vs_$tag"
  ip -n "$NS_ONB" route add 239.0.0.0/8 dev "vo_$tag"
  export NS_SIM NS_ONB
}
run_on() {
  local host="$1"; shift
  local ns="$NS_SIM"; [ "$host" = onb ] && ns="$NS_ONB"
  ip netns exec "$ns" "$@"
}
two_hosts_down() {
  local tag="$1"
  for ns in "pb_${tag}_sim" "pb_${tag}_onb"; do
    ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null || true
    ip netns del "$ns" 2>/dev/null || true
  done
}
