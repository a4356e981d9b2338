"use strict";
// uvms replay: a perspective view drawn on a 2D canvas. World z is up; units are metres.
(function () {
  const body = document.body;
  function fail(message) {
    body.dataset.status = "error: " + message;
  }
  window.addEventListener("error", (event) => fail(String(event.message)));
  const consoleError = console.error.bind(console);
  console.error = (...args) => {
    fail(args.map(String).join(" "));
    consoleError(...args);
  };

  const data = JSON.parse(document.getElementById("replay-data").textContent);
  const canvas = document.getElementById("scene");
  const ctx = canvas.getContext("2d");
  const slider = document.getElementById("slider");
  const playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const clock = document.getElementById("clock");
  const legend = document.getElementById("legend");
  const BACKGROUND = [11, 29, 46];
  const frames = data.t.length;
  slider.max = String(frames - 1);

  // ----------------------------------------------------------------------------- geometry
  const sub = (a, b) => [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
  const add = (a, b) => [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
  const scale = (a, s) => [a[0] * s, a[1] * s, a[2] * s];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
  const unit = (a) => scale(a, 1 / Math.hypot(a[0], a[1], a[2]));

  function rotation(roll, pitch, yaw) {
    // wRv = Rz(yaw) Ry(pitch) Rx(roll), as rows.
    const cr = Math.cos(roll), sr = Math.sin(roll), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const cy = Math.cos(yaw), sy = Math.sin(yaw);
    return [
      [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
      [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
      [-sp, cp * sr, cp * cr],
    ];
  }
  const apply = (R, v) => [dot(R[0], v), dot(R[1], v), dot(R[2], v)];

  // ------------------------------------------------------------------------------- camera
  const floor = data.seafloor;
  let floorLow = Infinity, floorHigh = -Infinity;
  for (const row of floor.z) for (const z of row) { floorLow = Math.min(floorLow, z); floorHigh = Math.max(floorHigh, z); }
  let pathHigh = -Infinity;
  for (const p of data.pose) pathHigh = Math.max(pathHigh, p[2]);
  const centre = [
    0.5 * (floor.x[0] + floor.x[floor.x.length - 1]),
    0.5 * (floor.y[0] + floor.y[floor.y.length - 1]),
    0.5 * (floorLow + pathHigh),
  ];
  const extent = Math.max(floor.x[floor.x.length - 1] - floor.x[0], floor.y[floor.y.length - 1] - floor.y[0], pathHigh - floorLow);
  const camera = { azimuth: -2.2, elevation: 0.55, distance: 1.0 * extent };
  let basis = null;

  function updateBasis() {
    const ce = Math.cos(camera.elevation);
    const eye = add(centre, scale([ce * Math.cos(camera.azimuth), ce * Math.sin(camera.azimuth), Math.sin(camera.elevation)], camera.distance));
    const forward = unit(sub(centre, eye));
    const right = unit(cross(forward, [0, 0, 1]));
    basis = { eye, forward, right, up: cross(right, forward), focal: 0.9 * Math.min(canvas.width, canvas.height) };
  }

  function project(p) {
    const d = sub(p, basis.eye);
    const depth = dot(d, basis.forward);
    if (depth < 0.05) return null;
    const s = basis.focal / depth;
    return [canvas.width / 2 + dot(d, basis.right) * s, canvas.height / 2 - dot(d, basis.up) * s, depth, s];
  }

  // -------------------------------------------------------------------------------- drawing
  function floorColour(z, light) {
    const k = floorHigh > floorLow ? (z - floorLow) / (floorHigh - floorLow) : 0.5;
    const base = [40 + 150 * k, 70 + 110 * k, 90 + 40 * k];
    const f = 0.45 + 0.55 * light;
    return `rgb(${(base[0] * f) | 0},${(base[1] * f) | 0},${(base[2] * f) | 0})`;
  }

  function drawSeafloor() {
    const quads = [];
    const sun = unit([0.4, 0.3, 1.0]);
    for (let j = 0; j + 1 < floor.y.length; j++) {
      for (let i = 0; i + 1 < floor.x.length; i++) {
        const corners = [
          [floor.x[i], floor.y[j], floor.z[j][i]],
          [floor.x[i + 1], floor.y[j], floor.z[j][i + 1]],
          [floor.x[i + 1], floor.y[j + 1], floor.z[j + 1][i + 1]],
          [floor.x[i], floor.y[j + 1], floor.z[j + 1][i]],
        ];
        const projected = corners.map(project);
        if (projected.some((p) => p === null)) continue;
        const normal = unit(cross(sub(corners[1], corners[0]), sub(corners[3], corners[0])));
        const height = 0.25 * (corners[0][2] + corners[1][2] + corners[2][2] + corners[3][2]);
        const depth = 0.25 * (projected[0][2] + projected[1][2] + projected[2][2] + projected[3][2]);
        quads.push({ projected, depth, colour: floorColour(height, Math.max(0, dot(normal, sun))) });
      }
    }
    quads.sort((a, b) => b.depth - a.depth);
    for (const quad of quads) {
      ctx.beginPath();
      quad.projected.forEach((p, k) => (k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
      ctx.closePath();
      ctx.fillStyle = quad.colour;
      ctx.fill();
      ctx.strokeStyle = "rgba(255,255,255,0.06)";
      ctx.stroke();
    }
  }

  function line(points, colour, width, dash) {
    const projected = points.map(project);
    ctx.beginPath();
    let started = false;
    for (const p of projected) {
      if (p === null) { started = false; continue; }
      if (started) ctx.lineTo(p[0], p[1]); else ctx.moveTo(p[0], p[1]);
      started = true;
    }
    ctx.strokeStyle = colour;
    ctx.lineWidth = width;
    ctx.setLineDash(dash || []);
    ctx.stroke();
    ctx.setLineDash([]);
  }

  function dotAt(point, colour, radius, label) {
    const p = project(point);
    if (p === null) return;
    ctx.beginPath();
    ctx.arc(p[0], p[1], radius, 0, 2 * Math.PI);
    ctx.fillStyle = colour;
    ctx.fill();
    if (label) {
      ctx.fillStyle = "#dde6ee";
      ctx.font = `${12 * devicePixelRatio}px system-ui, sans-serif`;
      ctx.fillText(label, p[0] + radius + 3, p[1] - radius - 2);
    }
  }

  function drawObjects() {
    for (const object of data.objects) {
      if (object.shape === "cylinder" && object.axis) {
        const half = scale(object.axis, 0.5 * object.length);
        const a = project(sub(object.centre, half)), b = project(add(object.centre, half));
        if (a === null || b === null) continue;
        ctx.beginPath();
        ctx.moveTo(a[0], a[1]);
        ctx.lineTo(b[0], b[1]);
        ctx.lineCap = "round";
        ctx.lineWidth = object.radius * (a[3] + b[3]);
        ctx.strokeStyle = "#8f969c";
        ctx.stroke();
        ctx.lineCap = "butt";
        dotAt(object.centre, "rgba(0,0,0,0)", 1, object.name);
      } else {
        const c = project(object.centre);
        if (c === null) continue;
        const gradient = ctx.createRadialGradient(c[0] - 0.3 * object.radius * c[3], c[1] - 0.3 * object.radius * c[3], 1, c[0], c[1], object.radius * c[3]);
        gradient.addColorStop(0, "#b49a7a");
        gradient.addColorStop(1, "#5a4634");
        ctx.beginPath();
        ctx.arc(c[0], c[1], Math.max(2, object.radius * c[3]), 0, 2 * Math.PI);
        ctx.fillStyle = gradient;
        ctx.fill();
        dotAt(object.centre, "rgba(0,0,0,0)", object.radius * c[3], object.name);
      }
    }
  }

  function drawVehicle(pose) {
    const R = rotation(pose[3], pose[4], pose[5]);
    const origin = [pose[0], pose[1], pose[2]];
    const [L, W, H] = data.box;
    const corner = (sx, sy, sz) => add(origin, apply(R, [sx * L / 2, sy * W / 2, sz * H / 2]));
    const faces = [
      [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1]],
      [[-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]],
      [[-1, -1, -1], [1, -1, -1], [1, -1, 1], [-1, -1, 1]],
      [[-1, 1, -1], [1, 1, -1], [1, 1, 1], [-1, 1, 1]],
      [[-1, -1, -1], [-1, 1, -1], [-1, 1, 1], [-1, -1, 1]],
      [[1, -1, -1], [1, 1, -1], [1, 1, 1], [1, -1, 1]],
    ].map((face) => face.map((s) => project(corner(s[0], s[1], s[2]))));
    const visible = faces.filter((face) => face.every((p) => p !== null));
    visible.sort((a, b) => b.reduce((s, p) => s + p[2], 0) - a.reduce((s, p) => s + p[2], 0));
    for (const face of visible) {
      ctx.beginPath();
      face.forEach((p, k) => (k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1])));
      ctx.closePath();
      ctx.fillStyle = "rgba(240, 196, 64, 0.45)";
      ctx.fill();
      ctx.strokeStyle = "rgba(255, 230, 150, 0.9)";
      ctx.lineWidth = 1;
      ctx.stroke();
    }
    const axes = [["#ff5a5a", [1, 0, 0]], ["#5ad25a", [0, 1, 0]], ["#5a9bff", [0, 0, 1]]];
    for (const [colour, axis] of axes) line([origin, add(origin, apply(R, axis))], colour, 2.5 * devicePixelRatio);
  }

  function draw(index) {
    updateBasis();
    ctx.fillStyle = `rgb(${BACKGROUND.join(",")})`;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    drawSeafloor();
    drawObjects();
    const path = data.pose.map((p) => [p[0], p[1], p[2]]);
    line(path, "rgba(120, 220, 255, 0.35)", 1.5 * devicePixelRatio, [6, 6]);
    line(path.slice(0, index + 1), "#78dcff", 2.5 * devicePixelRatio);
    for (const target of data.targets) dotAt(target.position, "#e070ff", 5 * devicePixelRatio, `target ${target.label}`);
    for (const goal of data.goals) dotAt(goal.position, "#6cf08a", 5 * devicePixelRatio, `goal ${goal.label}`);
    drawVehicle(data.pose[index]);
    const arm = data.arm[index];
    line(arm, "#ff9f43", 4 * devicePixelRatio);
    for (const joint of arm.slice(0, -1)) dotAt(joint, "#ffd2a1", 2.5 * devicePixelRatio);
    dotAt(arm[arm.length - 1], "#ffffff", 3.5 * devicePixelRatio);
    const phase = data.phase[index];
    clock.textContent = `t = ${data.t[index].toFixed(2)} / ${data.end_time.toFixed(2)} s   phase ${data.phases[phase]} (${phase + 1}/${data.phases.length})`;
    slider.value = String(index);
  }

  // ------------------------------------------------------------------------------ playback
  let current = 0, playing = false, simulated = 0, last = null;

  function frameAt(time) {
    let low = 0, high = frames - 1;
    while (low < high) {
      const middle = (low + high + 1) >> 1;
      if (data.t[middle] <= time) low = middle; else high = middle - 1;
    }
    return low;
  }

  function tick(now) {
    if (!playing) return;
    if (last !== null) simulated += ((now - last) / 1000) * Number(speedSelect.value);
    last = now;
    current = frameAt(simulated);
    draw(current);
    if (current >= frames - 1) { setPlaying(false); return; }
    requestAnimationFrame(tick);
  }

  function setPlaying(on) {
    playing = on;
    playButton.textContent = on ? "Pause" : "Play";
    if (on) {
      if (current >= frames - 1) current = 0;
      simulated = data.t[current];
      last = null;
      requestAnimationFrame(tick);
    }
  }

  playButton.addEventListener("click", () => setPlaying(!playing));
  slider.addEventListener("input", () => { current = Number(slider.value); simulated = data.t[current]; draw(current); });

  let drag = null;
  canvas.addEventListener("pointerdown", (event) => { drag = [event.clientX, event.clientY]; canvas.setPointerCapture(event.pointerId); });
  canvas.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (event) => {
    if (drag === null) return;
    camera.azimuth -= (event.clientX - drag[0]) * 0.008;
    camera.elevation = Math.min(1.5, Math.max(0.05, camera.elevation + (event.clientY - drag[1]) * 0.008));
    drag = [event.clientX, event.clientY];
    draw(current);
  });
  canvas.addEventListener("wheel", (event) => {
    event.preventDefault();
    camera.distance = Math.min(6 * extent, Math.max(0.1 * extent, camera.distance * Math.exp(event.deltaY * 0.001)));
    draw(current);
  }, { passive: false });

  function resize() {
    canvas.width = Math.max(1, canvas.clientWidth * devicePixelRatio);
    canvas.height = Math.max(1, canvas.clientHeight * devicePixelRatio);
    draw(current);
  }
  window.addEventListener("resize", resize);

  legend.innerHTML = [
    ["#f0c440", "vehicle (x red, y green, z blue)"], ["#ff9f43", "arm, tool (white)"], ["#78dcff", "trajectory"],
    ["#e070ff", "vehicle target"], ["#6cf08a", "tool goal"],
  ].map(([c, text]) => `<div><span class="swatch" style="background:${c}"></span>${text}</div>`).join("") +
    `<div>${data.title}: ${data.completed ? "completed" : "timed out"}; drag to orbit, wheel to zoom</div>`;

  // "#end" or "#t=12.5" opens the replay at that time.
  const hash = window.location.hash;
  if (hash === "#end") current = frames - 1;
  else if (hash.startsWith("#t=")) current = frameAt(Number(hash.slice(3)) || 0);
  resize();

  const pixels = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
  let drawn = 0;
  for (let k = 0; k < pixels.length; k += 16) {
    if (Math.abs(pixels[k] - BACKGROUND[0]) + Math.abs(pixels[k + 1] - BACKGROUND[1]) + Math.abs(pixels[k + 2] - BACKGROUND[2]) > 30) drawn++;
  }
  if (!body.dataset.status.startsWith("error")) body.dataset.status = drawn > 500 ? `drawn ${drawn}` : "error: empty canvas";
})();
