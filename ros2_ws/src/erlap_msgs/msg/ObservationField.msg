# A named slice of the flat observation vector.

string name     # e.g. "eef_pos", "cube_pos", "cube_to_eef"
uint32 start    # index of the first element
uint32 size     # number of elements
string frame    # frame the quantity is expressed in ("world" for this project's sims), empty for scalars
string unit     # m, rad, 1 (dimensionless) ...
