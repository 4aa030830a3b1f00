# Snakemake profile for a SLURM cluster (snakemake-executor-plugin-slurm 2.8.0:
# pip install -e ".[slurm]"). Run from the repository, on a login node:
#
#     snakemake --profile profiles/slurm [--configfile config/quick.yaml]
#
# Edit the two placeholders below (partition and account of your cluster). Each rule
# declares its own threads, runtime [min] and mem_mb (workflow/rules/*.smk); the values
# here are only fallbacks. Job logs: .snakemake/slurm_logs/rule_<rule>/<wildcards>/<jobid>.log
# (kept only for failed jobs, unless --slurm-keep-successful-logs), the rules' own logs
# under results/<campaign>/logs/.
executor: slurm
jobs: 100                         # jobs queued or running at once
default-resources:
  slurm_partition: "EDIT_ME_partition"   # sinfo -s lists the partitions
  slurm_account: "EDIT_ME_account"       # sacctmgr show assoc user=$USER format=account
  runtime: 60                     # minutes
  mem_mb: 1000
latency-wait: 60                  # seconds to wait for a job's outputs on the shared file system
retries: 1                        # a failed job is submitted once more; an interrupted run
                                  # resumes from its checkpoint (docs/campaign.md: "When a run is killed")
rerun-incomplete: true            # after a crash, incomplete outputs are re-made
keep-going: true                  # independent runs go on when one fails
max-jobs-per-second: 5
# The plugin asks sacct for job states (needs slurmdbd accounting). On a cluster without
# accounting, add  slurm-status-command: squeue  (it needs MinJobAge >= 120 s, see
# scontrol show config).
