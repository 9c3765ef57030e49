boxes:
- episode: 0
  view: agentview
  frame: 0
  object: red_cube
  box:
  - 23
  - 32
  - 27
  - 36
- episode: 0
  view: agentview
  frame: 0
  object: left_plate
  box:
  - 44
  - 36
  - 53
  - 43
- episode: 0
  view: agentview
  frame: 0
  object: green_cylinder
  box:
  - 32
  - 27
  - 34
  - 31
- episode: 0
  view: agentview
  frame: 0
  object: right_plate
  box:
  - 17
  - 27
  - 26
  - 33
- episode: 0
  view: wrist
  frame: 0
  object: red_cube
  box:
  - 46
  - 40
  - 51
  - 45
- episode: 0
  view: wrist
  frame: 0
  object: left_plate
  box:
  - 51
  - 0
  - 64
  - 14
- episode: 0
  view: wrist
  frame: 0
  object: green_cylinder
  box:
  - 36
  - 28
  - 41
  - 32
- episode: 0
  view: wrist
  frame: 0
  object: right_plate
  box:
  - 33
  - 41
  - 44
  - 53
