// The head on screen: loads an .afm.glb with three.js, keeps its morph targets, and binds every vertex
// to a head bone at the head pivot or to an eye bone at its eye centre (a child of the head bone), so
// that skinning after morphing does what the C++ player does: eye vertex v -> p + R_head (c - p + R_eye
// (v - c)), every other vertex v -> p + R_head (v - p) (docs/afm-format.md). Hidden parts stay hidden.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { FapMapping, AfmError } from './fap_mapping.js';

export class HeadView {
  constructor(container) {
    this.container = container;
    this.renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
    this.renderer.setPixelRatio(window.devicePixelRatio || 1);
    this.renderer.outputColorSpace = THREE.SRGBColorSpace;
    container.appendChild(this.renderer.domElement);
    this.scene = new THREE.Scene();
    this.scene.background = new THREE.Color(0xe8e8e8);
    this.scene.add(new THREE.HemisphereLight(0xffffff, 0x8a7f76, 1.6));
    const key = new THREE.DirectionalLight(0xffffff, 2.2);
    key.position.set(0.6, 0.8, 1.5);
    this.scene.add(key);
    this.camera = new THREE.PerspectiveCamera(30, 1, 0.01, 1000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = false;
    this.meshes = [];
    this.resize();
    new ResizeObserver(() => this.resize()).observe(container);
  }

  resize() {
    const w = Math.max(1, this.container.clientWidth);
    const h = Math.max(1, this.container.clientHeight);
    this.renderer.setSize(w, h, false);
    this.camera.aspect = w / h;
    this.camera.updateProjectionMatrix();
  }

  // Loads the head from an ArrayBuffer; returns its FapMapping. Throws AfmError for a bad file.
  async load(buffer, source) {
    let gltf;
    try {
      gltf = await new GLTFLoader().parseAsync(buffer, '');
    } catch (e) {
      throw new AfmError(`${source}: not a readable glTF binary (${e.message || e})`);
    }
    const json = gltf.parser.json;
    const extras = json.meshes && json.meshes[0] && json.meshes[0].extras;
    const facedrive = extras && extras.facedrive;
    const mapping = new FapMapping(facedrive, source);
    this.clear();
    const root = new THREE.Group();
    const pivot = new THREE.Vector3(...mapping.headPivot);
    const head = new THREE.Bone();
    head.position.copy(pivot);
    root.add(head);
    const bones = [head];
    const eyeBone = {};
    for (const part of ['left_eye', 'right_eye']) {
      const bone = new THREE.Bone();
      bone.position.set(...mapping.eyeCentres[part]).sub(pivot);
      head.add(bone);
      eyeBone[part] = bones.length;
      bones.push(bone);
    }
    root.updateMatrixWorld(true);
    const skeleton = new THREE.Skeleton(bones);
    const hidden = new Set(facedrive.hidden_parts || []);
    const parts = facedrive.parts || [];
    const primitives = [];
    gltf.scene.traverse((o) => {
      if (o.isMesh) {
        const a = gltf.parser.associations.get(o);
        if (a && a.meshes === 0) primitives.push({ mesh: o, primitive: a.primitives || 0 });
      }
    });
    if (primitives.length === 0) throw new AfmError(`${source}: the file has no mesh`);
    const targetCount = mapping.targets.length;
    let skinIndex = null;
    let skinWeight = null;
    for (const { mesh, primitive } of primitives) {
      const geometry = mesh.geometry;
      const morphs = (geometry.morphAttributes.position || []).length;
      if (morphs !== targetCount) throw new AfmError(`${source}: primitive ${primitive} has ${morphs} morph targets, extras list ${targetCount}`);
      const count = geometry.attributes.position.count;
      if (!skinIndex || skinIndex.count !== count) {
        const index = new Uint16Array(4 * count);
        const weight = new Float32Array(4 * count);
        for (let i = 0; i < count; ++i) weight[4 * i] = 1;
        for (const part of ['left_eye', 'right_eye']) {
          for (const v of mapping.eyeVertices[part]) if (v < count) index[4 * v] = eyeBone[part];
        }
        skinIndex = new THREE.BufferAttribute(index, 4);
        skinWeight = new THREE.BufferAttribute(weight, 4);
      }
      geometry.setAttribute('skinIndex', skinIndex);
      geometry.setAttribute('skinWeight', skinWeight);
      const skinned = new THREE.SkinnedMesh(geometry, mesh.material);
      skinned.name = mesh.name;
      skinned.frustumCulled = false; // the bones move it beyond its bounds
      const partName = facedrive.primitive_per_part && parts[primitive] ? parts[primitive].name : null;
      skinned.visible = !(partName && hidden.has(partName));
      root.add(skinned);
      skinned.bind(skeleton, new THREE.Matrix4());
      this.meshes.push(skinned);
    }
    this.scene.add(root);
    this.root = root;
    this.bones = { head, left_eye: bones[1], right_eye: bones[2] };
    this.mapping = mapping;
    this.frame(primitives.map((p) => p.mesh.geometry));
    return mapping;
  }

  clear() {
    if (this.root) this.scene.remove(this.root);
    this.meshes = [];
    this.root = null;
  }

  // Camera on +Z (the face's gaze) looking at the head's centre, far enough to see all of it.
  frame(geometries) {
    const box = new THREE.Box3();
    for (const g of geometries) {
      g.computeBoundingBox();
      box.union(g.boundingBox);
    }
    const centre = box.getCenter(new THREE.Vector3());
    const size = box.getSize(new THREE.Vector3());
    const radius = 0.5 * Math.max(size.x, size.y);
    const distance = (1.25 * radius) / Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2));
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.camera.position.set(centre.x, centre.y, box.max.z + distance);
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
  }

  // Applies a pose from FapMapping.pose.
  apply(pose) {
    for (const mesh of this.meshes) {
      const influences = mesh.morphTargetInfluences;
      for (let k = 0; k < pose.weights.length; ++k) influences[k] = pose.weights[k];
    }
    for (const part of ['head', 'left_eye', 'right_eye']) {
      const q = pose.rotations[part] || [0, 0, 0, 1];
      this.bones[part].quaternion.set(q[0], q[1], q[2], q[3]);
    }
  }

  project(point) {
    const v = new THREE.Vector3(point[0], point[1], point[2]).project(this.camera);
    const canvas = this.renderer.domElement;
    return { x: ((v.x + 1) / 2) * canvas.clientWidth, y: ((1 - v.y) / 2) * canvas.clientHeight };
  }

  appliedWeights() {
    return this.meshes.length ? Array.from(this.meshes[0].morphTargetInfluences) : [];
  }

  render() {
    this.controls.update();
    this.renderer.render(this.scene, this.camera);
  }
}
