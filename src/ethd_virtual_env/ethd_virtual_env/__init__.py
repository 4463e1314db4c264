"""Virtual environment: 2-D scene, avatar distances and normals, node."""
