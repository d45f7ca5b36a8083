// The three.js classes `kessler view` uses (scripts/vendor-three.sh bundles them).
export { WebGLRenderer, Scene, PerspectiveCamera, BufferGeometry, Float32BufferAttribute, BufferAttribute, Line, LineLoop, LineSegments, LineBasicMaterial, LineDashedMaterial, Mesh, MeshBasicMaterial, MeshLambertMaterial, MeshPhongMaterial, SphereGeometry, Points, PointsMaterial, Color, Vector2, Vector3, Raycaster, AmbientLight, DirectionalLight, Group, CanvasTexture, Sprite, SpriteMaterial } from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
