# One object of the virtual scene, exactly as the virtual environment holds it (a shape of the
# shape registry: half_plane, disc, box, hole, or a plug-in's), so that the controller can
# compute distances and normals to it at its own rate.

string id                           # the object's id in the scene
string type                         # the shape's scene-file type, e.g. "half_plane", "disc"
float64[] values                    # m (and unit vectors), the shape's fields flattened in
                                    # declaration order, e.g. half_plane: point x, y, normal x, y;
                                    # disc and hole: center x, y, radius; box: min x, y, max x, y
