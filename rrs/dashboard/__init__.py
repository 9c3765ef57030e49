"""``rrs dashboard``: a local web application to run a RAIN policy and to label seed boxes.

Two pages, served with their own static files (no network): **Act** (:mod:`.act`) drives a
robot through lerobot's robot interface (the embedded MuJoCo scene here) with a policy
and a task registry, streams every camera with the target mask and the plan, and takes
overrides and clicks (click-to-act); **Label** (:mod:`.label`) steps through a dataset's
frames, takes seed boxes, tracks them and writes ``boxes.yaml`` for ``rrs annotate``.
The HTTP and websocket routes are :mod:`.app`; ``rrs run`` is the Act loop headless
(:mod:`.headless`).
"""
