// The report's mode viewer (chisel.studies.viewer): one self-contained, offline page script.
// Data: a JSON block holding the surface (points [mm], centred; triangles) and per mode the
// vertex displacement scaled to max |u| = 1, as base64 little-endian Float32/Uint32 arrays.
// Drawing: WebGL 1 (per-vertex colour |u|, two-sided Lambert light, orthographic view), or a
// 2D-canvas painter's algorithm where WebGL is not available. Drag rotates, the wheel zooms,
// the select picks the mode, the checkbox animates u(t) = a L sin(2 pi t / T) phi.
(function (id) {
  "use strict";
  const root = document.getElementById(id);
  const D = JSON.parse(document.getElementById(id + "-data").textContent);
  const bytes = (b64) => Uint8Array.from(atob(b64), (ch) => ch.charCodeAt(0)).buffer;
  const P = new Float32Array(bytes(D.points));
  const T = new Uint32Array(bytes(D.triangles));
  const U = D.modes.map((m) => new Float32Array(bytes(m.u)));
  const nv = P.length / 3;
  const canvas = root.querySelector("canvas");
  const select = root.querySelector("select");
  const animate = root.querySelector("input.animate");
  const amplitude = root.querySelector("input.amplitude");
  const caption = root.querySelector(".caption");
  const X = new Float32Array(P.length), N = new Float32Array(P.length);
  const C = new Float32Array(P.length);
  let yaw = D.view.yaw, pitch = D.view.pitch, zoom = 1.0, mode = 0, dirty = true;
  const start = performance.now();

  const STOPS = [[0.267, 0.005, 0.329], [0.230, 0.322, 0.546], [0.128, 0.567, 0.551],
                 [0.369, 0.789, 0.383], [0.993, 0.906, 0.144]];  // viridis at 0, .25, .5, .75, 1
  function colour(v, out, i) {
    const x = Math.min(Math.max(v, 0), 1) * 4, k = Math.min(Math.floor(x), 3), f = x - k;
    for (let c = 0; c < 3; c++) out[i + c] = STOPS[k][c] * (1 - f) + STOPS[k + 1][c] * f;
  }
  function setMode(k) {
    mode = k;
    const u = U[k];
    for (let i = 0; i < nv; i++) {
      colour(Math.hypot(u[3 * i], u[3 * i + 1], u[3 * i + 2]), C, 3 * i);
    }
    caption.textContent = D.modes[k].label + "; displacement scaled to " +
      Math.round(100 * amplitude.value) + " % of the length";
    dirty = true;
  }
  function deform(phase) {
    const u = U[mode], s = amplitude.value * D.length * phase;
    for (let i = 0; i < P.length; i++) X[i] = P[i] + s * u[i];
    N.fill(0);
    for (let t = 0; t < T.length; t += 3) {
      const a = 3 * T[t], b = 3 * T[t + 1], c = 3 * T[t + 2];
      const e1 = [X[b] - X[a], X[b + 1] - X[a + 1], X[b + 2] - X[a + 2]];
      const e2 = [X[c] - X[a], X[c + 1] - X[a + 1], X[c + 2] - X[a + 2]];
      const n = [e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                 e1[0] * e2[1] - e1[1] * e2[0]];
      for (const v of [a, b, c]) for (let j = 0; j < 3; j++) N[v + j] += n[j];
    }
  }
  function rotation() {
    // base: model z (the chisel's axis) to screen x, model x to screen y; then yaw, pitch
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    const B = [[0, 0, 1], [1, 0, 0], [0, 1, 0]];
    const Ry = [[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]];
    const Rx = [[1, 0, 0], [0, cp, -sp], [0, sp, cp]];
    const mul = (A, M) => A.map((r) => [0, 1, 2].map((j) => r[0] * M[0][j] + r[1] * M[1][j] +
                                                         r[2] * M[2][j]));
    return mul(Rx, mul(Ry, B));
  }
  function scales() {
    const k = 1.8 * zoom / (D.length * (1 + 2 * amplitude.value));
    return [k, k * canvas.width / canvas.height];
  }

  const gl = canvas.getContext("webgl", {preserveDrawingBuffer: true, antialias: false});
  let draw;
  if (gl && gl.getExtension("OES_element_index_uint")) {
    draw = webgl(gl);
    root.dataset.renderer = "webgl";
  } else {
    draw = painter(canvas.getContext("2d"));
    root.dataset.renderer = "2d";
  }

  function webgl(gl) {
    const VS = "attribute vec3 p, n, c; uniform mat3 R; uniform vec2 k; varying vec3 v;" +
      "void main(){vec3 q=R*p; vec3 m=normalize(R*n+1e-12); v=c*(0.3+0.7*abs(m.z));" +
      "gl_Position=vec4(q.x*k.x, q.y*k.y, -0.5*q.z*k.x, 1.0);}";
    const FS = "precision mediump float; varying vec3 v; void main(){gl_FragColor=vec4(v,1.0);}";
    const program = gl.createProgram();
    for (const [type, src] of [[gl.VERTEX_SHADER, VS], [gl.FRAGMENT_SHADER, FS]]) {
      const s = gl.createShader(type);
      gl.shaderSource(s, src);
      gl.compileShader(s);
      gl.attachShader(program, s);
    }
    gl.linkProgram(program);
    gl.useProgram(program);
    const buffers = {};
    for (const name of ["p", "n", "c"]) {
      buffers[name] = gl.createBuffer();
      const loc = gl.getAttribLocation(program, name);
      gl.bindBuffer(gl.ARRAY_BUFFER, buffers[name]);
      gl.enableVertexAttribArray(loc);
      gl.vertexAttribPointer(loc, 3, gl.FLOAT, false, 0, 0);
    }
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, gl.createBuffer());
    gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, T, gl.STATIC_DRAW);
    gl.enable(gl.DEPTH_TEST);
    return function () {
      for (const [name, data] of [["p", X], ["n", N], ["c", C]]) {
        gl.bindBuffer(gl.ARRAY_BUFFER, buffers[name]);
        gl.bufferData(gl.ARRAY_BUFFER, data, gl.DYNAMIC_DRAW);
      }
      const R = rotation();
      const columns = [0, 1, 2].flatMap((j) => [R[0][j], R[1][j], R[2][j]]);
      gl.uniformMatrix3fv(gl.getUniformLocation(program, "R"), false, columns);
      gl.uniform2fv(gl.getUniformLocation(program, "k"), scales());
      gl.viewport(0, 0, canvas.width, canvas.height);
      gl.clearColor(1, 1, 1, 1);
      gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
      gl.drawElements(gl.TRIANGLES, T.length, gl.UNSIGNED_INT, 0);
    };
  }

  function painter(ctx) {
    const order = Array.from({length: T.length / 3}, (_, i) => i);
    return function () {
      const R = rotation(), [kx, ky] = scales(), w = canvas.width, h = canvas.height;
      const Q = new Float32Array(P.length);
      for (let i = 0; i < P.length; i += 3) {
        for (let r = 0; r < 3; r++) {
          Q[i + r] = R[r][0] * X[i] + R[r][1] * X[i + 1] + R[r][2] * X[i + 2];
        }
      }
      const depth = (t) => Q[3 * T[3 * t] + 2] + Q[3 * T[3 * t + 1] + 2] + Q[3 * T[3 * t + 2] + 2];
      order.sort((a, b) => depth(a) - depth(b));
      ctx.fillStyle = "#fff";
      ctx.fillRect(0, 0, w, h);
      for (const t of order) {
        const v = [T[3 * t], T[3 * t + 1], T[3 * t + 2]];
        let nz = 0, len = 0;
        for (let r = 0; r < 3; r++) {
          let s = 0;
          for (const i of v) s += R[r][0] * N[3 * i] + R[r][1] * N[3 * i + 1] + R[r][2] * N[3 * i + 2];
          len += s * s;
          if (r === 2) nz = s;
        }
        const light = 0.3 + 0.7 * Math.abs(nz) / Math.sqrt(len + 1e-30);
        const rgb = [0, 1, 2].map((c) => Math.round(255 * light * (C[3 * v[0] + c] +
                                   C[3 * v[1] + c] + C[3 * v[2] + c]) / 3));
        ctx.fillStyle = "rgb(" + rgb.join(",") + ")";
        ctx.beginPath();
        v.forEach((i, j) => {
          const x = (0.5 + 0.5 * Q[3 * i] * kx) * w, y = (0.5 - 0.5 * Q[3 * i + 1] * ky) * h;
          if (j === 0) ctx.moveTo(x, y); else ctx.lineTo(x, y);
        });
        ctx.fill();
      }
    };
  }

  function frame(now) {
    if (animate.checked || dirty) {
      deform(animate.checked ? Math.sin(2 * Math.PI * (now - start) / D.period_ms) : 1.0);
      draw();
      dirty = false;
    }
    requestAnimationFrame(frame);
  }
  let drag = null;
  canvas.addEventListener("pointerdown", (e) => { drag = [e.clientX, e.clientY]; });
  window.addEventListener("pointerup", () => { drag = null; });
  canvas.addEventListener("pointermove", (e) => {
    if (!drag) return;
    yaw += 0.01 * (e.clientX - drag[0]);
    pitch += 0.01 * (e.clientY - drag[1]);
    drag = [e.clientX, e.clientY];
    dirty = true;
  });
  canvas.addEventListener("wheel", (e) => {
    e.preventDefault();
    zoom *= Math.exp(-0.001 * e.deltaY);
    dirty = true;
  }, {passive: false});
  select.addEventListener("change", () => setMode(Number(select.value)));
  amplitude.addEventListener("input", () => setMode(mode));
  animate.addEventListener("change", () => { dirty = true; });
  setMode(0);
  requestAnimationFrame(frame);
})(document.currentScript.dataset.viewer);
