tasks:
- drawer
methods:
- leacl
- human
- no-acl
- sparse
- league
seeds:
- 0
- 1
- 2
- 3
- 4
steps:
  drawer: 1000000
episodes: 1000
settings: {}
