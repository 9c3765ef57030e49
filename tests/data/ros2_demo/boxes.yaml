boxes:
- episode: 0
  view: agentview
  frame: 0
  object: blue_block
  box:
  - 27
  - 38
  - 31
  - 43
- episode: 0
  view: agentview
  frame: 0
  object: left_plate
  box:
  - 46
  - 29
  - 55
  - 35
- episode: 0
  view: wrist
  frame: 0
  object: left_plate
  box:
  - 36
  - 0
  - 48
  - 12
