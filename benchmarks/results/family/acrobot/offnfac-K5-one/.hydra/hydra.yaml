hydra:
  run:
    dir: ${out}
  sweep:
    dir: multirun/campaign/${campaign.name}/${now:%Y-%m-%d_%H-%M-%S}
    subdir: ${hydra:job.num}-${hydra:job.override_dirname}
  launcher:
    _target_: hydra._internal.core_plugins.basic_launcher.BasicLauncher
  sweeper:
    _target_: hydra._internal.core_plugins.basic_sweeper.BasicSweeper
    max_batch_size: null
    params: null
  help:
    app_name: nfac-campaign
    header: '${hydra.help.app_name} is powered by Hydra.

      '
    footer: 'Powered by Hydra (https://hydra.cc)

      Use --hydra-help to view Hydra specific help

      '
    template: "nfac-campaign: run a campaign (agents x worlds x seeds) on joblib workers.\n\
      \n  nfac-campaign                                  the quick campaign -> runs/quick/\n\
      \  nfac-campaign campaign=figure2 workers=2       the paper's Figure 2 campaign\n\
      \  nfac-campaign backend=dask dask.scheduler_address=tcp://head:8786\n  nfac-campaign\
      \ campaign.seeds=30 campaign.worlds=[cartpole] out=runs/mine\n  nfac-campaign\
      \ -m campaign.seeds=8,16       a sweep: one campaign directory per point\n \
      \ nfac-campaign campaign=figure2 estimate=true   its cost, from a measured sample\n\
      \  nfac-campaign campaign.overrides.cacla-cartpole.tuned=FILE   a run's tuned\
      \ file\n  nfac-campaign out=runs/mine                resume runs/mine as it\
      \ was defined\n\nCampaigns (campaign=NAME): figure2, quick, defined in sweeps/campaign/NAME.yaml.\n\
      Rerun the same command to resume; a campaign grows by more seeds (campaign.seeds=16\
      \ after\n8: the new seeds' chunks are added, the old ones kept); any other change\
      \ is refused unless\nfresh=true. Piped or under SLURM, progress is a log line\
      \ a minute (no bar frames).\nTab completion: eval \"$$(nfac-campaign -sc install=bash)\"\
      \n\n== Config ==\n$CONFIG\n$FLAGS_HELP"
  hydra_help:
    template: 'Hydra (${hydra.runtime.version})

      See https://hydra.cc for more info.


      == Flags ==

      $FLAGS_HELP


      == Configuration groups ==

      Compose your configuration from those groups (For example, append hydra/job_logging=disabled
      to command line)


      $HYDRA_CONFIG_GROUPS


      Use ''--cfg hydra'' to Show the Hydra config.

      '
    hydra_help: ???
  hydra_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][HYDRA] %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
    root:
      level: INFO
      handlers:
      - console
    loggers:
      logging_example:
        level: DEBUG
    disable_existing_loggers: false
  job_logging:
    version: 1
    formatters:
      simple:
        format: '[%(asctime)s][%(name)s][%(levelname)s] - %(message)s'
    handlers:
      console:
        class: logging.StreamHandler
        formatter: simple
        stream: ext://sys.stdout
      file:
        class: logging.FileHandler
        formatter: simple
        filename: ${hydra.runtime.output_dir}/${hydra.job.name}.log
    root:
      level: INFO
      handlers:
      - console
      - file
    disable_existing_loggers: false
  env: {}
  mode: RUN
  searchpath:
  - pkg://sweeps
  callbacks: {}
  output_subdir: .hydra
  overrides:
    hydra:
    - hydra.mode=RUN
    task:
    - campaign=family
    - campaign.agents=[offnfac]
    - campaign.worlds=[acrobot]
    - campaign.overrides.offnfac.agent.buffer_episodes=5
    - campaign.overrides.offnfac.agent.trace=one
    - workers=2
    - progress=false
    - out=/work/main/benchmarks/results/family/acrobot/offnfac-K5-one
  job:
    name: nfac-campaign
    chdir: null
    override_dirname: campaign.agents=[offnfac],campaign.overrides.offnfac.agent.buffer_episodes=5,campaign.overrides.offnfac.agent.trace=one,campaign.worlds=[acrobot],campaign=family,out=/work/main/benchmarks/results/family/acrobot/offnfac-K5-one
    id: ???
    num: ???
    config_name: campaign
    env_set: {}
    env_copy: []
    config:
      override_dirname:
        kv_sep: '='
        item_sep: ','
        exclude_keys:
        - workers
        - backend
        - progress
        - checkpoint_every
        - dask.scheduler_address
  runtime:
    version: 1.3.8
    version_base: '1.3'
    cwd: /work/wt-studies
    config_sources:
    - path: hydra.conf
      schema: pkg
      provider: hydra
    - path: conf
      schema: pkg
      provider: main
    - path: sweeps
      schema: pkg
      provider: hydra.searchpath in main
    - path: ''
      schema: structured
      provider: schema
    output_dir: /work/main/benchmarks/results/family/acrobot/offnfac-K5-one
    choices:
      env: null
      preset: null
      campaign: family
      hydra/env: default
      hydra/callbacks: null
      hydra/job_logging: default
      hydra/hydra_logging: default
      hydra/hydra_help: default
      hydra/help: default
      hydra/sweeper: basic
      hydra/launcher: basic
      hydra/output: default
  verbose: false
