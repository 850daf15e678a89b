"""What every TopoPatrol package shares, at the bottom of the layering (it imports no
other project package): reading configs and checking values (:mod:`.config`), atomic
file output (:mod:`.atomic`), path arguments and their messages (:mod:`.paths`), the
command-line front (:mod:`.cli`) and the data root outside the repository
(:mod:`.data`)."""
