# The live view node's parameters, in generate_parameter_library's form; the tables of
# docs/parameters.md are generated from it (tools/parameter_tables.py).
foxglove_view:
  address:
    type: string
    default_value: 127.0.0.1
    description: >-
      Address to listen on. The default serves this machine only; another address (0.0.0.0:
      every interface) lets anyone who can reach the port see every served topic, without
      authentication.
    read_only: true
    validation:
      not_empty<>: null
  port:
    type: int
    default_value: 8765
    description: WebSocket port (0 picks a free one, printed at start).
    read_only: true
    validation:
      bounds<>: [0, 65535]
  topics:
    type: string_array
    default_value: []
    description: >-
      Topics to serve. Empty: every topic with a publisher, looked for again every 0.25 s.
    read_only: true
  include_hidden:
    type: bool
    default_value: false
    description: >-
      Also serve hidden topics (a name part starting with _) when serving all topics.
    read_only: true
