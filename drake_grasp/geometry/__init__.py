"""The objects (geometry layer): the object interface and every convex object the contacts
move on.

* :mod:`~drake_grasp.geometry.convex_object` -- the object interface (:class:`ConvexObject`);
* :mod:`~drake_grasp.geometry.polygons` -- the planar objects: the convex polygon and the circle;
* :mod:`~drake_grasp.geometry.polytope` -- convex polytopes from points (hull, facets, symmetries);
* :mod:`~drake_grasp.geometry.solids` -- the sphere, the cylinder and convex polyhedra;
* :mod:`~drake_grasp.geometry.meshes` -- solids from mesh files (their convex hulls);
* :mod:`~drake_grasp.geometry.catalog` -- the catalog: Fig 8's objects and the solids by name.
"""
