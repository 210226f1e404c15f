# Sourced by submit.sh and status.sh: reads the settings that submit.sh saved in an output folder
# (OUT/submit.conf, key=value lines) into conf_suite, conf_shards and conf_bench_args.
read_submit_conf() {
  conf_suite="" conf_shards="" conf_bench_args=""
  local key value
  while IFS='=' read -r key value; do
    case $key in
      suite) conf_suite=$value ;;
      shards) conf_shards=$value ;;
      bench_args) conf_bench_args=$value ;;
    esac
  done <"$1"
}
