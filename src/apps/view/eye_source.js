// Eye sources: what the operator's headset shows as the robot's eyes. The operator page only calls
// an eye source's draw() once per displayed frame and reads its `eyes` count, so a real camera stream
// can replace the rendered one with the same two members: e.g. an <img> on an MJPEG URL or a <video>
// on a WebRTC stream drawn into the canvas, one per eye.
import * as THREE from 'three';

/// Renders the streamed robot state from the eye frames of the URDF (one: mono; two: stereo, side by
/// side, left first). The camera looks along the frame's x axis with z up (the URDF's head frame
/// convention here: x forward, y left, z up).
export class RenderedEyeSource {
  constructor(world, renderer, eyeFrames, fovDeg = 70) {
    this.world = world;
    this.renderer = renderer;
    this.frames = eyeFrames.map((n) => world.robot.links[n] || world.robot.frames?.[n]).filter(Boolean);
    if (this.frames.length === 0 && world.robot.links.head) this.frames = [world.robot.links.head];
    this.eyes = Math.max(1, Math.min(2, this.frames.length));
    this.cameras = [];
    for (let i = 0; i < this.eyes; ++i) {
      const c = new THREE.PerspectiveCamera(fovDeg, 1, 0.03, 60);
      this.cameras.push(c);
    }
    // x forward in the frame: a three.js camera looks along its -z; rotate so that -z_cam = x_frame, y_cam = z_frame.
    // 3 cm ahead of the frame: the head frame sits inside the head's sphere.
    this.frameToCamera = new THREE.Matrix4().makeTranslation(0.03, 0, 0).multiply(
      new THREE.Matrix4().makeBasis(new THREE.Vector3(0, -1, 0), new THREE.Vector3(0, 0, 1), new THREE.Vector3(-1, 0, 0)));
    this.draws = 0;
  }

  draw() {
    const r = this.renderer;
    const size = r.getSize(new THREE.Vector2());
    const w = size.x / this.eyes, h = size.y;
    this.world.robot.updateMatrixWorld(true);
    r.setScissorTest(true);
    this.cameras.forEach((cam, i) => {
      const m = this.frames[Math.min(i, this.frames.length - 1)].matrixWorld.clone().multiply(this.frameToCamera);
      m.decompose(cam.position, cam.quaternion, cam.scale);
      cam.scale.set(1, 1, 1);
      cam.aspect = w / h;
      cam.updateProjectionMatrix();
      cam.updateMatrixWorld(true);
      r.setViewport(i * w, 0, w, h);
      r.setScissor(i * w, 0, w, h);
      r.render(this.world.scene, cam);
    });
    r.setScissorTest(false);
    this.draws += 1;
    return true;
  }
}
