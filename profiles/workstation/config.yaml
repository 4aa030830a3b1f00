# Snakemake profile for one machine: snakemake --profile profiles/workstation [--configfile ...]
# Every job runs one single-threaded engine process (NUMBA_NUM_THREADS = threads = 1), so
# "all" runs as many simulations side by side as there are cores; set a number (cores: 2)
# to leave cores free. With  resources: {mem_mb: 16000}  Snakemake also keeps the sum of the
# rules' mem_mb under that.
executor: local
cores: all
latency-wait: 5
rerun-incomplete: true
keep-going: true
