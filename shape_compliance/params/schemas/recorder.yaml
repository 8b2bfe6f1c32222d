# The recorder node's parameters, in generate_parameter_library's form; the tables of
# docs/parameters.md are generated from it (tools/parameter_tables.py).
recorder:
  output:
    type: string
    default_value: ''
    description: >-
      Bag directory to create; must not exist or be empty.
      Default: runs/<YYYY_MM_DD-HH_MM_SS>.
  topics:
    type: string_array
    default_value: []
    description: >-
      Topics to record. Empty: every topic with a publisher, looked for again every
      0.25 s.
  compression:
    type: string
    default_value: none
    description: MCAP chunk compression.
    validation:
      one_of<>: [[none, zstd, lz4]]
  duration:
    type: double
    default_value: 0.0
    description: Stop after this many seconds (wall clock); 0 records until stopped.
    validation:
      gt_eq<>: [0.0]
  chunk_size:
    type: int
    default_value: 1048576
    description: Close an MCAP chunk once it holds this many bytes.
    validation:
      gt_eq<>: [1]
  chunk_interval:
    type: double
    default_value: 1.0
    description: >-
      Close an MCAP chunk once it is this many seconds old; bounds what a crash can lose.
      0 disables the bound.
    validation:
      gt_eq<>: [0.0]
  min_free_space_mb:
    type: int
    default_value: 64
    description: Refuse to start with less free disk space than this [MiB].
    validation:
      gt_eq<>: [0]
  queue_seconds:
    type: double
    default_value: 2.0
    description: >-
      The writer queue holds this many seconds of the highest message rate seen (at least
      1000 messages); a message that finds it full (the writer fell behind that long) is
      dropped and counted per topic, on /diagnostics, at stop and in the bag.
    validation:
      gt<>: [0.0]
  include_hidden:
    type: bool
    default_value: false
    description: >-
      Also record hidden topics (a name part starting with _) when recording all topics.
