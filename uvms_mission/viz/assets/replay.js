"use strict";
// uvms replay: a perspective view drawn on a 2D canvas, and a strip of the task values and
// activations under it. World z is up; units are metres.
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
  const strip = document.getElementById("strip-canvas");
  const sctx = strip.getContext("2d");
  const slider = document.getElementById("slider");
  const playButton = document.getElementById("play");
  const speedSelect = document.getElementById("speed");
  const followBox = document.getElementById("follow");
  const frameButton = document.getElementById("frame");
  const taskSelect = document.getElementById("task");
  const readout = document.getElementById("readout");
  const clock = document.getElementById("clock");
  const legend = document.getElementById("legend");
  const BACKGROUND = [11, 29, 46];
  const STRIP_BACKGROUND = [14, 34, 54];
  const TASK_COLOURS = ["#4fc3f7", "#ffb74d", "#81c784", "#e57373", "#ba68c8", "#fff176", "#4db6ac", "#f48fb1", "#bcaaa4", "#90a4ae"];
  const frames = data.t.length;
  const tasks = data.tasks;
  slider.max = String(frames - 1);
  const px = () => devicePixelRatio;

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
  const path = data.pose.map((p) => [p[0], p[1], p[2]]);
  const vehicleRadius = 0.5 * Math.hypot(data.box[0], data.box[1], data.box[2]);
  const camera = { azimuth: -2.2, elevation: 0.55, distance: 10, centre: path[0] };
  const FIT_MARGIN = 0.88; // share of the half-width / half-height the framed points may use
  let basis = null;

  function orientation() {
    const ce = Math.cos(camera.elevation);
    const backward = [ce * Math.cos(camera.azimuth), ce * Math.sin(camera.azimuth), Math.sin(camera.elevation)];
    const forward = scale(backward, -1);
    const right = unit(cross(forward, [0, 0, 1]));
    return { forward, right, up: cross(right, forward), focal: 0.9 * Math.min(canvas.width, canvas.height) };
  }

  function updateBasis() {
    const o = orientation();
    basis = { ...o, eye: sub(camera.centre, scale(o.forward, camera.distance)) };
  }

  function project(p) {
    const d = sub(p, basis.eye);
    const depth = dot(d, basis.forward);
    if (depth < 0.05) return null;
    const s = basis.focal / depth;
    return [canvas.width / 2 + dot(d, basis.right) * s, canvas.height / 2 - dot(d, basis.up) * s, depth, s];
  }

  // Centre the camera on the points (each a ball of radius `pad`) and move it back just enough that
  // every one is in view, for the current orbit angles.
  function fit(points, pad) {
    const o = orientation();
    const halfWidth = (canvas.width / 2) * FIT_MARGIN, halfHeight = (canvas.height / 2) * FIT_MARGIN;
    let centre = scale(points.reduce((s, p) => add(s, p), [0, 0, 0]), 1 / points.length);
    // Balance the points across the view: centre of their extent along the screen's right and up.
    let aLow = Infinity, aHigh = -Infinity, bLow = Infinity, bHigh = -Infinity;
    for (const p of points) {
      const d = sub(p, centre), a = dot(d, o.right), b = dot(d, o.up);
      aLow = Math.min(aLow, a - pad); aHigh = Math.max(aHigh, a + pad);
      bLow = Math.min(bLow, b - pad); bHigh = Math.max(bHigh, b + pad);
    }
    centre = add(centre, add(scale(o.right, 0.5 * (aLow + aHigh)), scale(o.up, 0.5 * (bLow + bHigh))));
    let distance = 0.5;
    for (const p of points) {
      const d = sub(p, centre), along = dot(d, o.forward);
      // Perspective: the screen offset is focal * lateral / (distance + along).
      distance = Math.max(
        distance,
        (Math.abs(dot(d, o.right)) + pad) * o.focal / halfWidth - along,
        (Math.abs(dot(d, o.up)) + pad) * o.focal / halfHeight - along,
        pad + 0.3 - along,
      );
    }
    camera.centre = centre;
    camera.distance = distance;
  }

  function objectPoints() {
    const points = [];
    for (const object of data.objects) {
      if (object.shape === "cylinder" && object.axis) {
        const half = scale(object.axis, 0.5 * object.length);
        points.push(sub(object.centre, half), add(object.centre, half));
      } else {
        points.push(object.centre);
      }
    }
    return points;
  }

  // Everything the mission is about: the trajectory, the arm, the targets and goals, and the objects
  // near the path (a site's rock the vehicle never goes near is not worth shrinking the view for).
  const OBJECT_REACH = 5.0; // [m]
  const FOLLOW_REACH = 3.0; // [m] targets and goals this close to the vehicle stay in view when following
  const distanceToPath = (p) => Math.min(...path.map((q) => Math.hypot(...sub(p, q))));
  const sceneOfInterest = [
    ...path,
    ...data.arm[0], ...data.arm[frames - 1],
    ...data.targets.map((target) => target.position),
    ...data.goals.map((goal) => goal.position),
    ...objectPoints().filter((p) => distanceToPath(p) < OBJECT_REACH),
  ];

  function frameAll() {
    fit(sceneOfInterest, vehicleRadius);
  }

  function frameVehicle(index) {
    const centre = path[index];
    const near = [...data.targets.map((t) => t.position), ...data.goals.map((g) => g.position), ...objectPoints()]
      .filter((p) => Math.hypot(...sub(p, centre)) < FOLLOW_REACH);
    fit([centre, ...data.arm[index], ...near], vehicleRadius + 0.5);
    camera.centre = centre;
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

  // Labels are collected while drawing and placed last, clear of each other and of the vehicle.
  let labels = [];
  let screenBoxes = [];

  function dotAt(point, colour, radius, label) {
    const p = project(point);
    if (p === null) return;
    ctx.beginPath();
    ctx.arc(p[0], p[1], radius, 0, 2 * Math.PI);
    ctx.fillStyle = colour;
    ctx.fill();
    if (label) labels.push({ x: p[0], y: p[1], radius, text: label, colour });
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
        // The label hangs from one end of the pipe, where it does not cover the work at its middle.
        labels.push({ x: a[0], y: a[1], radius: object.radius * a[3], text: object.name, colour: "#8f969c" });
      } else {
        const c = project(object.centre);
        if (c === null) continue;
        const radius = Math.max(2, object.radius * c[3]);
        const gradient = ctx.createRadialGradient(c[0] - 0.3 * radius, c[1] - 0.3 * radius, 1, c[0], c[1], radius);
        gradient.addColorStop(0, "#b49a7a");
        gradient.addColorStop(1, "#5a4634");
        ctx.beginPath();
        ctx.arc(c[0], c[1], radius, 0, 2 * Math.PI);
        ctx.fillStyle = gradient;
        ctx.fill();
        labels.push({ x: c[0], y: c[1], radius, text: object.name, colour: "#b49a7a" });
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
    for (const [colour, axis] of axes) line([origin, add(origin, apply(R, axis))], colour, 2.5 * px());
    const outline = visible.flat();
    for (const [, axis] of axes) { const tip = project(add(origin, apply(R, axis))); if (tip) outline.push(tip); }
    return outline;
  }

  function screenBox(points, pad) {
    const xs = points.map((p) => p[0]), ys = points.map((p) => p[1]);
    return { x0: Math.min(...xs) - pad, y0: Math.min(...ys) - pad, x1: Math.max(...xs) + pad, y1: Math.max(...ys) + pad };
  }
  const overlaps = (a, b) => a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;

  // The overlays of the view (legend, world axes, scale bar), as boxes labels stay out of.
  function overlayBoxes() {
    const r = legend.getBoundingClientRect(), v = canvas.getBoundingClientRect();
    return [
      { x0: (r.left - v.left) * px(), y0: (r.top - v.top) * px(), x1: (r.right - v.left) * px(), y1: (r.bottom - v.top) * px() },
      { x0: 0, y0: canvas.height - 106 * px(), x1: 242 * px(), y1: canvas.height },
    ];
  }

  // Greedy placement: for each label the nearest offset (in growing rings around its point) whose
  // box overlaps no placed label, vehicle, marker or overlay; a leader line joins it to its point.
  const ANGLES = [-0.6, -2.5, 0.6, 2.5, -1.57, 1.57, 0, 3.14];
  function placeLabels() {
    let crowded = 0;
    const font = 12 * px();
    ctx.font = `${font}px system-ui, sans-serif`;
    const placed = [...screenBoxes, ...overlayBoxes()];
    for (const label of labels) placed.push(screenBox([[label.x, label.y]], label.radius + 2 * px()));
    for (const label of labels) {
      const width = ctx.measureText(label.text).width + 8 * px(), height = font + 6 * px();
      let chosen = null, first = null;
      for (const ring of [16, 34, 56, 84, 120]) {
        for (const angle of ANGLES) {
          const reach = label.radius + ring * px();
          const ax = label.x + Math.cos(angle) * reach, ay = label.y + Math.sin(angle) * reach;
          const x0 = Math.cos(angle) > 0.3 ? ax : Math.cos(angle) < -0.3 ? ax - width : ax - width / 2;
          const y0 = Math.sin(angle) > 0.3 ? ay : Math.sin(angle) < -0.3 ? ay - height : ay - height / 2;
          const box = { x0, y0, x1: x0 + width, y1: y0 + height };
          if (first === null) first = box;
          const inside = box.x0 >= 0 && box.y0 >= 0 && box.x1 <= canvas.width && box.y1 <= canvas.height;
          if (inside && !placed.some((other) => overlaps(box, other))) { chosen = box; break; }
        }
        if (chosen) break;
      }
      const box = chosen || first;
      if (!chosen) crowded++;
      placed.push(box);
      const tx = Math.min(Math.max(label.x, box.x0), box.x1), ty = Math.min(Math.max(label.y, box.y0), box.y1);
      ctx.beginPath();
      ctx.moveTo(label.x, label.y);
      ctx.lineTo(tx, ty);
      ctx.strokeStyle = "rgba(221, 230, 238, 0.7)";
      ctx.lineWidth = 1 * px();
      ctx.stroke();
      ctx.fillStyle = "rgba(11, 29, 46, 0.78)";
      ctx.fillRect(box.x0, box.y0, box.x1 - box.x0, box.y1 - box.y0);
      ctx.fillStyle = label.colour;
      ctx.fillRect(box.x0, box.y0, 3 * px(), box.y1 - box.y0);
      ctx.fillStyle = "#dde6ee";
      ctx.textBaseline = "middle";
      ctx.fillText(label.text, box.x0 + 6 * px(), (box.y0 + box.y1) / 2);
      ctx.textBaseline = "alphabetic";
    }
    // For tests and the curious: how many labels found no clear place.
    body.dataset.labels = `${labels.length} placed, ${crowded} overlapping`;
  }

  // World axes (directions only) and a scale bar, true at the distance of the view's centre.
  function drawWorldAxesAndScale() {
    const font = 12 * px();
    ctx.font = `${font}px system-ui, sans-serif`;
    const ox = 44 * px(), oy = canvas.height - 44 * px(), length = 30 * px();
    ctx.fillStyle = "rgba(11, 29, 46, 0.7)";
    ctx.fillRect(6 * px(), canvas.height - 100 * px(), 230 * px(), 94 * px());
    const axes = [["x", "#ff7a7a", [1, 0, 0]], ["y", "#7ae07a", [0, 1, 0]], ["z", "#7aaaff", [0, 0, 1]]];
    for (const [name, colour, axis] of axes) {
      const ex = ox + dot(axis, basis.right) * length, ey = oy - dot(axis, basis.up) * length;
      ctx.beginPath();
      ctx.moveTo(ox, oy);
      ctx.lineTo(ex, ey);
      ctx.strokeStyle = colour;
      ctx.lineWidth = 2 * px();
      ctx.stroke();
      ctx.fillStyle = colour;
      ctx.fillText(name, ex + (ex - ox) * 0.25 - 3 * px(), ey + (ey - oy) * 0.25 + 4 * px());
    }
    ctx.fillStyle = "#dde6ee";
    ctx.fillText("world", ox - 24 * px(), canvas.height - 84 * px());
    const metre = basis.focal / camera.distance; // pixels per metre at the view's centre
    const target = 110 * px() / metre;
    const power = Math.pow(10, Math.floor(Math.log10(target)));
    const bar = [5, 2, 1].map((k) => k * power).find((v) => v <= target) || power;
    const x0 = 110 * px(), y = canvas.height - 30 * px(), x1 = x0 + bar * metre;
    ctx.beginPath();
    ctx.moveTo(x0, y - 5 * px()); ctx.lineTo(x0, y); ctx.lineTo(x1, y); ctx.lineTo(x1, y - 5 * px());
    ctx.strokeStyle = "#dde6ee";
    ctx.lineWidth = 2 * px();
    ctx.stroke();
    ctx.fillText(`${bar >= 1 ? bar : bar.toPrecision(1)} m`, x0, y - 10 * px());
    ctx.fillStyle = "rgba(221, 230, 238, 0.6)";
    ctx.fillText("at the view centre", x0, y + 16 * px());
  }

  // Share of the framed points inside the view and how much of the view they span (widest of width
  // and height): the whole scene of interest, or the vehicle and its arm when following.
  function framing(index) {
    const points = (followBox.checked ? [path[index], ...data.arm[index]] : sceneOfInterest).map(project);
    const inside = points.filter((p) => p !== null && p[0] >= 0 && p[1] >= 0 && p[0] <= canvas.width && p[1] <= canvas.height);
    if (!inside.length) return "0 0";
    const box = screenBox(inside, 0);
    const span = Math.max((box.x1 - box.x0) / canvas.width, (box.y1 - box.y0) / canvas.height);
    return `${(inside.length / points.length).toFixed(3)} ${span.toFixed(3)}`;
  }

  function draw(index) {
    if (followBox.checked) camera.centre = path[index];
    updateBasis();
    labels = [];
    ctx.fillStyle = `rgb(${BACKGROUND.join(",")})`;
    ctx.fillRect(0, 0, canvas.width, canvas.height);
    drawSeafloor();
    drawObjects();
    line(path, "rgba(120, 220, 255, 0.35)", 1.5 * px(), [6, 6]);
    line(path.slice(0, index + 1), "#78dcff", 2.5 * px());
    for (const target of data.targets) dotAt(target.position, "#e070ff", 5 * px(), target.label);
    for (const goal of data.goals) dotAt(goal.position, "#6cf08a", 5 * px(), goal.label);
    const outline = drawVehicle(data.pose[index]);
    const arm = data.arm[index];
    line(arm, "#ff9f43", 4 * px());
    for (const joint of arm.slice(0, -1)) dotAt(joint, "#ffd2a1", 2.5 * px());
    dotAt(arm[arm.length - 1], "#ffffff", 3.5 * px());
    const armOnScreen = arm.map(project).filter((p) => p !== null);
    screenBoxes = [outline, armOnScreen].filter((points) => points.length).map((points) => screenBox(points, 4 * px()));
    placeLabels();
    drawWorldAxesAndScale();
    const phase = data.phase[index];
    clock.textContent = `t = ${data.t[index].toFixed(2)} / ${data.end_time.toFixed(2)} s   phase ${data.phases[phase]} (${phase + 1}/${data.phases.length})`;
    slider.value = String(index);
    body.dataset.frame = String(index);
    body.dataset.framing = framing(index);
    drawStripCursor(index);
  }

  // --------------------------------------------------------------------------------- strip
  // Two panels sharing the time axis: the control variable x.<id> (log scale when it spans
  // decades, always for all tasks together: their units differ) and the activation A.<id>.
  let stripBase = null, stripFrame = null, shown = [];
  const T0 = data.t[0], T1 = Math.max(data.t[frames - 1], T0 + 1e-9);

  function stripGeometry() {
    const s = px();
    const left = 64 * s, right = strip.width - 10 * s, top = 16 * s, bottom = strip.height - 18 * s;
    const split = top + 0.58 * (bottom - top);
    return { left, right, values: [top, split - 6 * s], activations: [split + 6 * s, bottom] };
  }
  const timeToX = (g, t) => g.left + ((t - T0) / (T1 - T0)) * (g.right - g.left);
  const xToTime = (g, x) => T0 + Math.min(1, Math.max(0, (x - g.left) / (g.right - g.left))) * (T1 - T0);

  function niceStep(span, count) {
    const raw = span / count, power = Math.pow(10, Math.floor(Math.log10(raw)));
    return [1, 2, 5, 10].map((k) => k * power).find((v) => v >= raw);
  }

  function valueScale(selected) {
    const all = [];
    for (const task of selected) for (const v of task.x) if (v !== null && isFinite(v)) all.push(v);
    if (!all.length) return { log: false, low: 0, high: 1 };
    const positive = all.filter((v) => v > 0);
    const high = Math.max(...all), low = Math.min(...all);
    const log = positive.length > 0 && (selected.length > 1 || (low > 0 && high >= 100 * low));
    if (log) {
      const top = Math.log10(Math.max(...positive));
      return { log: true, low: Math.max(Math.log10(Math.min(...positive)), top - 6) - 0.1, high: top + 0.1 };
    }
    const pad = 0.08 * (high - low || Math.abs(high) || 1);
    return { log: false, low: Math.min(0, low) - (low < 0 ? pad : 0), high: high + pad };
  }

  function valueY(g, scaleOf, v) {
    const [y0, y1] = g.values;
    const u = scaleOf.log ? Math.log10(Math.max(v, Math.pow(10, scaleOf.low))) : v;
    return y1 - ((u - scaleOf.low) / (scaleOf.high - scaleOf.low)) * (y1 - y0);
  }
  const activationY = (g, a) => g.activations[1] - a * (g.activations[1] - g.activations[0]);

  function curve(c, g, values, toY, colour) {
    c.beginPath();
    let started = false;
    for (let k = 0; k < frames; k++) {
      const v = values[k];
      if (v === null) { started = false; continue; }
      const x = timeToX(g, data.t[k]), y = toY(v);
      if (started) c.lineTo(x, y); else c.moveTo(x, y);
      started = true;
    }
    c.strokeStyle = colour;
    c.lineWidth = 1.5 * px();
    c.stroke();
  }

  function renderStripBase() {
    stripBase = document.createElement("canvas");
    stripBase.width = strip.width;
    stripBase.height = strip.height;
    const c = stripBase.getContext("2d");
    const g = stripGeometry(), s = px();
    c.fillStyle = `rgb(${STRIP_BACKGROUND.join(",")})`;
    c.fillRect(0, 0, strip.width, strip.height);
    c.font = `${11 * s}px system-ui, sans-serif`;
    // Phases: shaded spans and their names along the top.
    let start = 0;
    for (let k = 1; k <= frames; k++) {
      if (k < frames && data.phase[k] === data.phase[start]) continue;
      const x0 = timeToX(g, data.t[start]), x1 = timeToX(g, data.t[Math.min(k, frames - 1)]);
      c.fillStyle = data.phase[start] % 2 ? "rgba(255,255,255,0.05)" : "rgba(255,255,255,0.02)";
      c.fillRect(x0, g.values[0], x1 - x0, g.activations[1] - g.values[0]);
      c.fillStyle = "rgba(221,230,238,0.65)";
      c.fillText(data.phases[data.phase[start]], x0 + 3 * s, 12 * s);
      start = k;
    }
    const scaleOf = valueScale(shown.map((i) => tasks[i]));
    // Panel frames, axis labels and ticks.
    c.strokeStyle = "rgba(221,230,238,0.25)";
    c.lineWidth = 1;
    for (const [y0, y1] of [g.values, g.activations]) c.strokeRect(g.left, y0, g.right - g.left, y1 - y0);
    c.fillStyle = "rgba(221,230,238,0.8)";
    c.textAlign = "right";
    c.textBaseline = "middle";
    const ticks = [];
    if (scaleOf.log) {
      // One label per decade, or fewer when the panel is short.
      const perDecade = (g.values[1] - g.values[0]) / (scaleOf.high - scaleOf.low);
      const every = Math.max(1, Math.ceil((14 * s) / perDecade));
      for (let e = Math.floor(scaleOf.high); e >= Math.ceil(scaleOf.low); e -= every) ticks.push([Math.pow(10, e), e >= -2 && e <= 3 ? String(+Math.pow(10, e).toPrecision(1)) : `1e${e}`]);
    } else {
      const step = niceStep(scaleOf.high - scaleOf.low, 3);
      for (let v = Math.ceil(scaleOf.low / step) * step; v <= scaleOf.high; v += step) ticks.push([v, `${+v.toPrecision(3)}`]);
    }
    for (const [v, text] of ticks) {
      const y = valueY(g, scaleOf, v);
      c.fillText(text, g.left - 4 * s, y);
      c.fillRect(g.left, y, g.right - g.left, 0.5);
    }
    for (const a of [0, 1]) c.fillText(String(a), g.left - 4 * s, activationY(g, a));
    c.save();
    c.translate(12 * s, (g.values[0] + g.values[1]) / 2);
    c.rotate(-Math.PI / 2);
    c.textAlign = "center";
    const unitOf = shown.length === 1 ? tasks[shown[0]].unit : "";
    c.fillText(`x${unitOf ? " [" + unitOf + "]" : ""}${scaleOf.log ? " log" : ""}`, 0, 0);
    c.restore();
    c.save();
    c.translate(12 * s, (g.activations[0] + g.activations[1]) / 2);
    c.rotate(-Math.PI / 2);
    c.textAlign = "center";
    c.fillText("A", 0, 0);
    c.restore();
    c.textAlign = "center";
    c.textBaseline = "top";
    const step = niceStep(T1 - T0, 8);
    for (let t = Math.ceil(T0 / step) * step; t <= T1 + 1e-9; t += step) {
      const x = timeToX(g, t);
      c.textAlign = x < g.left + 10 * s ? "left" : x > g.right - 10 * s ? "right" : "center";
      c.fillText(`${+t.toPrecision(4)} s`, x, g.activations[1] + 3 * s);
    }
    c.textAlign = "left";
    c.textBaseline = "alphabetic";
    for (const i of shown) {
      const colour = TASK_COLOURS[i % TASK_COLOURS.length];
      curve(c, g, tasks[i].x, (v) => valueY(g, scaleOf, v), colour);
      curve(c, g, tasks[i].A, (a) => activationY(g, a), colour);
    }
    stripFrame = { g, scaleOf };
    const pixels = c.getImageData(0, 0, stripBase.width, stripBase.height).data;
    let drawn = 0;
    for (let k = 0; k < pixels.length; k += 16) {
      if (Math.abs(pixels[k] - STRIP_BACKGROUND[0]) + Math.abs(pixels[k + 1] - STRIP_BACKGROUND[1]) + Math.abs(pixels[k + 2] - STRIP_BACKGROUND[2]) > 60) drawn++;
    }
    body.dataset.strip = tasks.length ? `drawn ${drawn}` : "no tasks";
  }

  const format = (v) => (v === null ? "n/a" : Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(2) : v.toPrecision(3));

  function drawStripCursor(index) {
    if (stripBase === null) return;
    const { g, scaleOf } = stripFrame, s = px();
    sctx.drawImage(stripBase, 0, 0);
    const x = timeToX(g, data.t[index]);
    sctx.fillStyle = "#ffffff";
    sctx.fillRect(x - 0.75 * s, g.values[0], 1.5 * s, g.activations[1] - g.values[0]);
    const rows = [];
    for (const i of shown) {
      const task = tasks[i], colour = TASK_COLOURS[i % TASK_COLOURS.length];
      const value = task.x[index], activation = task.A[index];
      sctx.fillStyle = colour;
      if (value !== null) { sctx.beginPath(); sctx.arc(x, valueY(g, scaleOf, value), 3 * s, 0, 2 * Math.PI); sctx.fill(); }
      if (activation !== null) { sctx.beginPath(); sctx.arc(x, activationY(g, activation), 3 * s, 0, 2 * Math.PI); sctx.fill(); }
      const unitText = task.unit && task.unit !== "-" ? " " + task.unit : "";
      rows.push(`<tr data-task="${i}"><td><span class="swatch" style="background:${colour}"></span>${task.id}</td>` +
        `<td>${format(value)}${unitText}</td><td>A ${activation === null ? "n/a" : activation.toFixed(2)}</td></tr>`);
    }
    readout.innerHTML = rows.join("");
  }

  function selectTasks() {
    shown = taskSelect.value === "all" ? tasks.map((_, i) => i) : [Number(taskSelect.value)];
    renderStripBase();
    drawStripCursor(current);
  }

  taskSelect.innerHTML = `<option value="all">all tasks</option>` + tasks.map((task, i) => `<option value="${i}">${task.id}</option>`).join("");
  taskSelect.addEventListener("change", selectTasks);
  // Clicking a task in the readout shows it alone; clicking it again shows all tasks.
  readout.addEventListener("click", (event) => {
    const row = event.target.closest("tr");
    if (!row) return;
    taskSelect.value = taskSelect.value === row.dataset.task ? "all" : row.dataset.task;
    selectTasks();
  });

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

  function seek(index) {
    current = index;
    simulated = data.t[current];
    draw(current);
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
  slider.addEventListener("input", () => seek(Number(slider.value)));
  followBox.addEventListener("change", () => {
    if (followBox.checked) frameVehicle(current); else frameAll();
    draw(current);
  });
  frameButton.addEventListener("click", () => { followBox.checked = false; frameAll(); draw(current); });

  // Clicking or dragging on the strip seeks to that time.
  let seeking = false;
  function seekStrip(event) {
    const rect = strip.getBoundingClientRect();
    seek(frameAt(xToTime(stripFrame.g, (event.clientX - rect.left) * px())));
  }
  strip.addEventListener("pointerdown", (event) => { seeking = true; strip.setPointerCapture(event.pointerId); seekStrip(event); });
  strip.addEventListener("pointermove", (event) => { if (seeking) seekStrip(event); });
  strip.addEventListener("pointerup", () => { seeking = false; });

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
    camera.distance = Math.min(2000, Math.max(0.3, camera.distance * Math.exp(event.deltaY * 0.001)));
    draw(current);
  }, { passive: false });

  function resize() {
    canvas.width = Math.max(1, canvas.clientWidth * px());
    canvas.height = Math.max(1, canvas.clientHeight * px());
    strip.width = Math.max(1, strip.clientWidth * px());
    strip.height = Math.max(1, strip.clientHeight * px());
    if (followBox.checked) frameVehicle(current); else frameAll();
    renderStripBase();
    draw(current);
  }
  window.addEventListener("resize", resize);

  // The legend lists what this scene has, nothing else.
  const entries = [["#f0c440", "vehicle (x red, y green, z blue)"], ["#ff9f43", "arm, tool (white)"], ["#78dcff", "trajectory (dashed: to come)"]];
  if (data.targets.length) entries.push(["#e070ff", "vehicle target"]);
  if (data.goals.length) entries.push(["#6cf08a", "tool goal"]);
  for (const object of data.objects) entries.push([object.shape === "cylinder" ? "#8f969c" : "#b49a7a", object.name]);
  legend.innerHTML = entries.map(([c, text]) => `<div><span class="swatch" style="background:${c}"></span>${text}</div>`).join("") +
    `<div>${data.title}: ${data.completed ? "completed" : "timed out"}; drag to orbit, wheel to zoom</div>`;

  // "#end", "#t=12.5", optionally with "&follow", opens the replay at that time.
  for (const part of window.location.hash.slice(1).split("&")) {
    if (part === "end") current = frames - 1;
    else if (part.startsWith("t=")) current = frameAt(Number(part.slice(2)) || 0);
    else if (part === "follow") followBox.checked = true;
  }
  shown = tasks.map((_, i) => i);
  resize();

  const pixels = ctx.getImageData(0, 0, canvas.width, canvas.height).data;
  let drawn = 0;
  for (let k = 0; k < pixels.length; k += 16) {
    if (Math.abs(pixels[k] - BACKGROUND[0]) + Math.abs(pixels[k + 1] - BACKGROUND[1]) + Math.abs(pixels[k + 2] - BACKGROUND[2]) > 30) drawn++;
  }
  if (!body.dataset.status.startsWith("error")) body.dataset.status = drawn > 500 ? `drawn ${drawn}` : "error: empty canvas";
})();
