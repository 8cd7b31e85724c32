/* The explorer of the static book: the paper's RK4 in the reader's browser.
 *
 * No kernel, no network, no library: this file is the whole program. It finds every
 * element of class "sam-static-explorer" (markup written by
 * sam.book.pages.staticexplorer.static_explorer_html, its configuration as JSON in the attribute
 * data-sam-explorer), wires its sliders and number boxes, and on each change
 *
 *   1. integrates the swinging Atwood's machine with the paper's fixed-step RK4, in
 *      the arithmetic order of the Python package (sam/core/rk4.py, sam/core/model.py):
 *      k = dt * f(y); stage inputs y + k1/2, y + k2/2, y + k3; update
 *      y + k1/6 + k2/3 + k3/3 + k4/6 summed left to right; n = int(t_max/dt) grid
 *      points; before step i stop when r <= threshold * r0 ("singular"); a non-finite
 *      update ends the run, the failed step dropped ("overflow");
 *   2. draws the paper's polar figure on the canvas (the angle plotted as -theta,
 *      zero at the bottom, counter-clockwise; the radius in m);
 *   3. writes the readout with the same fields and number formats as the Python
 *      explorer's (sam.book.chapters.explorer.readout_fields).
 *
 * The last run is window.samExplorer.last (arrays r, rdot, theta, thetadot; status,
 * t_end, readout), so that a test can compare it with sam.simulate.
 */
(function () {
  "use strict";

  // ---- the model and the paper's RK4 -------------------------------------------------
  // sam.core.model.accel: (rdot, rddot, thetadot, thetaddot), the paper's operation order.
  function integrate(mu, g, y0, dt, n, stop) {
    var r = new Float64Array(n), rd = new Float64Array(n), th = new Float64Array(n), thd = new Float64Array(n);
    var a = y0[0], b = y0[1], c = y0[2], d = y0[3];
    r[0] = a; rd[0] = b; th[0] = c; thd[0] = d;
    var m = n, code = 0, mu1 = 1 + mu, gmu = g * mu;
    for (var i = 0; i < n - 1; i++) {
      if (a <= stop) { code = 1; m = i + 1; break; }
      // k1 = dt * f(y)
      var k1a = dt * b,
          k1b = dt * (((a / mu1) * Math.pow(d, 2)) + (((g * Math.cos(c)) - gmu) / mu1)),
          k1c = dt * d,
          k1d = dt * (-((g * Math.sin(c)) / a) - (2 * (b * d)) / a);
      // k2 = dt * f(y + k1/2)
      var pa = a + k1a / 2, pb = b + k1b / 2, pc = c + k1c / 2, pd = d + k1d / 2;
      var k2a = dt * pb,
          k2b = dt * (((pa / mu1) * Math.pow(pd, 2)) + (((g * Math.cos(pc)) - gmu) / mu1)),
          k2c = dt * pd,
          k2d = dt * (-((g * Math.sin(pc)) / pa) - (2 * (pb * pd)) / pa);
      // k3 = dt * f(y + k2/2)
      pa = a + k2a / 2; pb = b + k2b / 2; pc = c + k2c / 2; pd = d + k2d / 2;
      var k3a = dt * pb,
          k3b = dt * (((pa / mu1) * Math.pow(pd, 2)) + (((g * Math.cos(pc)) - gmu) / mu1)),
          k3c = dt * pd,
          k3d = dt * (-((g * Math.sin(pc)) / pa) - (2 * (pb * pd)) / pa);
      // k4 = dt * f(y + k3)
      pa = a + k3a / 1; pb = b + k3b / 1; pc = c + k3c / 1; pd = d + k3d / 1;
      var k4a = dt * pb,
          k4b = dt * (((pa / mu1) * Math.pow(pd, 2)) + (((g * Math.cos(pc)) - gmu) / mu1)),
          k4c = dt * pd,
          k4d = dt * (-((g * Math.sin(pc)) / pa) - (2 * (pb * pd)) / pa);
      var za = a + k1a / 6 + k2a / 3 + k3a / 3 + k4a / 6,
          zb = b + k1b / 6 + k2b / 3 + k3b / 3 + k4b / 6,
          zc = c + k1c / 6 + k2c / 3 + k3c / 3 + k4c / 6,
          zd = d + k1d / 6 + k2d / 3 + k3d / 3 + k4d / 6;
      if (!(isFinite(za) && isFinite(zb) && isFinite(zc) && isFinite(zd))) { code = 2; m = i + 1; break; }
      r[i + 1] = za; rd[i + 1] = zb; th[i + 1] = zc; thd[i + 1] = zd;
      a = za; b = zb; c = zc; d = zd;
    }
    return {r: r.subarray(0, m), rdot: rd.subarray(0, m), theta: th.subarray(0, m), thetadot: thd.subarray(0, m),
            m: m, code: code};
  }

  var STATUSES = ["completed", "singular", "overflow"];

  // sam.core.model.energy, per point: 1/2 (1+mu) rdot^2 + 1/2 r^2 thetadot^2 + g r (mu - cos theta)
  function energyAt(run, i, mu, g) {
    var r = run.r[i], rd = run.rdot[i], thd = run.thetadot[i];
    return 0.5 * (1 + mu) * (rd * rd) + 0.5 * (r * r) * (thd * thd) + g * r * (mu - Math.cos(run.theta[i]));
  }

  // ---- Python's number formats (str.format), for a readout equal to the Python one ----
  function expo(e) { return (e < 0 ? "-" : "+") + (Math.abs(e) < 10 ? "0" : "") + Math.abs(e); }
  function fmtE(x, p) {  // "{:.pe}"
    if (!isFinite(x)) return isNaN(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    var s = x.toExponential(p), k = s.indexOf("e");
    return s.slice(0, k) + "e" + expo(parseInt(s.slice(k + 1), 10));
  }
  function stripZeros(s) { return s.indexOf(".") < 0 ? s : s.replace(/0+$/, "").replace(/\.$/, ""); }
  function fmtG(x, p) {  // "{:.pg}" (p = 6 for "{:g}")
    if (!isFinite(x)) return isNaN(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    if (p === undefined) p = 6;
    if (p === 0) p = 1;
    if (x === 0) return (1 / x < 0) ? "-0" : "0";
    var s = x.toExponential(p - 1), k = s.indexOf("e"), e = parseInt(s.slice(k + 1), 10);
    if (e >= -4 && e < p) return stripZeros(x.toFixed(p - 1 - e));
    return stripZeros(s.slice(0, k)) + "e" + expo(e);
  }
  // sam.core.figures.theta_ticks: the label of a spoke at display angle deg is the physical angle it shows
  // (the paper's flip: theta = -deg, in (-180, 180], signed with a true minus)
  function thetaLabel(deg) {
    var th = ((((-deg + 180) % 360) + 360) % 360) - 180;
    if (th === -180) th = 180;
    return (th === 0 || th === 180 ? "" : (th > 0 ? "+" : "\u2212")) + Math.abs(th) + "\u00b0";
  }
  function fmtF(x, p) { return isFinite(x) ? x.toFixed(p) : (isNaN(x) ? "nan" : (x > 0 ? "inf" : "-inf")); }
  // sam.book.pages.numberformat: the book's one rule for writing a number (decompose), and e-notation text
  // written by it in Unicode (unicode_text, sam.book.chapters.explorer.powers): 6.723e-09 -> 6.723 × 10⁻⁹,
  // 1e+20 -> 10²⁰, 2.500e+00 -> 2.500, 0.0e+00 -> 0. A power of ten only for exponents below -3 or from 6.
  var FIXED_FROM = -3, POWER_FROM = 6;
  var SUP = {"0": "\u2070", "1": "\u00b9", "2": "\u00b2", "3": "\u00b3", "4": "\u2074", "5": "\u2075",
             "6": "\u2076", "7": "\u2077", "8": "\u2078", "9": "\u2079", "-": "\u207b"};
  function trimZeros(s) { return s.indexOf(".") < 0 ? s : s.replace(/0+$/, "").replace(/\.$/, ""); }
  // numberformat.decompose: {sign, mantissa, exponent (null: none)}
  function decompose(x, digits, keepZeros, plus) {
    if (x !== x) return {sign: "", mantissa: "n/a", exponent: null};
    var neg = x < 0 || (x === 0 && 1 / x < 0);
    if (!isFinite(x)) return {sign: neg ? "-" : (plus || ""), mantissa: "inf", exponent: null};
    if (x === 0) return {sign: "", mantissa: "0", exponent: null};
    var s = Math.abs(x).toExponential(digits - 1), k = s.indexOf("e"), mant = s.slice(0, k);
    var n = parseInt(s.slice(k + 1), 10), sign = neg ? "-" : (plus || "");
    if (n >= FIXED_FROM && n < POWER_FROM) {
      var text = parseFloat(mant + "e" + n).toFixed(Math.max(digits - 1 - n, 0));
      return {sign: sign, mantissa: keepZeros ? text : trimZeros(text), exponent: null};
    }
    return {sign: sign, mantissa: keepZeros ? mant : trimZeros(mant), exponent: n};
  }
  // numberformat.Written.unicode
  function writtenUnicode(w) {
    if (w.mantissa === "inf") return w.sign + "\u221e";
    if (w.exponent === null) return w.sign + w.mantissa;
    var power = "10" + String(w.exponent).split("").map(function (c) { return SUP[c]; }).join("");
    return w.sign + (w.mantissa === "1" ? power : w.mantissa + " \u00d7 " + power);
  }
  // numberformat.from_etext: e-notation as written, with its digits (trailing zeros kept)
  function fromEtext(mantissa, exponent) {
    var sign = (mantissa[0] === "+" || mantissa[0] === "-") ? mantissa[0] : "", body = mantissa.replace(/^[+-]/, "");
    var digits = body.replace(".", "").replace(/^0+/, "").length || 1;
    var x = parseFloat(body + "e" + parseInt(exponent, 10));
    if (x === 0) return {sign: "", mantissa: "0", exponent: null};
    if (!isFinite(x)) return {sign: sign, mantissa: body, exponent: parseInt(exponent, 10)};  // past 1.8e308
    return decompose(sign === "-" ? -x : x, Math.min(digits, 17), true, sign === "+" ? "+" : "");
  }
  // numberformat.E_NUMBER and unicode_text
  var E_NUMBER = /(?<![\w.])([+-]?\d+(?:\.\d+)?)e([+-]\d+|\d+(?=\b))(?!\w|\.\d)/g;
  function powers(text) {
    return text.replace(E_NUMBER, function (_, mantissa, exponent) { return writtenUnicode(fromEtext(mantissa, exponent)); });
  }
  function numberUnicode(x, digits, keepZeros) { return writtenUnicode(decompose(x, digits, keepZeros)); }
  function fmtInt(n) { return String(n).replace(/\B(?=(\d{3})+(?!\d))/g, ","); }  // "{:,}"
  function pyRepr(x) {  // repr(float)
    if (!isFinite(x)) return isNaN(x) ? "nan" : (x > 0 ? "inf" : "-inf");
    if (x === 0) return (1 / x < 0) ? "-0.0" : "0.0";
    var s = x.toExponential(), k = s.indexOf("e"), e = parseInt(s.slice(k + 1), 10);
    var digits = s.slice(0, k).replace(".", "").replace("-", ""), sign = x < 0 ? "-" : "";
    if (e < -4 || e >= 16) {
      return sign + digits[0] + (digits.length > 1 ? "." + digits.slice(1) : "") + "e" + expo(e);
    }
    if (e < 0) return sign + "0." + "0".repeat(-e - 1) + digits;
    if (digits.length <= e + 1) return sign + digits + "0".repeat(e + 1 - digits.length) + ".0";
    return sign + digits.slice(0, e + 1) + "." + digits.slice(e + 1);
  }

  // sam.core.trajectory.paper_message
  function paperMessage(status, tEnd, threshold, r0) {
    if (status === "singular") {
      var pct = fmtF(threshold * r0 * 100, 4), text =
        "The trajectory came within the threshold for identifying a singularity (" + pct + "% of r0). " +
        "The program has finished early (" + fmtF(tEnd, 2) + " s) to avoid infinities.";
      if (pct !== fmtF(threshold * 100, 4)) {
        text += " [sam: the paper's program prints threshold * r0 * 100 as this percentage, which is a " +
          "percentage of r0 only when r0 = 1; the threshold is " + fmtF(threshold * 100, 4) + "% of r0, " +
          "r <= " + fmtG(threshold * r0) + " m.]";
      }
      return text;
    }
    if (status === "overflow") {
      return "A Runtime Warning was triggered, indicating infinities as r->0. " +
        "Increase the singularity threshold. As a result, plotting procedures " +
        "have been abandoned to avoid an erroneous display.";
    }
    return "Calculation was successful.";
  }

  // ---- one run, and its readout ----------------------------------------------------
  var DEG = Math.PI / 180;  // math.radians(x) is x * (pi / 180)

  /** Run the explorer values v (degrees) and return {status, t_end, arrays..., fields}. */
  function run(v, specs) {
    for (var i = 0; i < specs.length; i++) {
      var s = specs[i], x = v[s.name];
      var inRange = s.options ? s.options.some(function (o) { return Math.abs(o - x) <= 1e-12 * Math.abs(o); })
                              : (x >= s.min && x <= s.max);
      if (typeof x !== "number" || !isFinite(x) || !inRange) {
        var allowed = s.options ? "one of " + s.options.map(function (o) { return fmtG(o); }).join(", ")
                                : "in [" + fmtG(s.min) + ", " + fmtG(s.max) + "]" + (s.unit ? " " + s.unit : "");
        var got = (typeof x === "number" && !isNaN(x)) ? fmtG(x, 12) : "not a number";
        return {error: s.name + " must be " + allowed + " for the explorer (got " + got + ")",
                fields: [["status", "Outcome", "invalid parameters"],
                         ["error", "Error", s.name + " must be " + allowed + " for the explorer (got " + got + ")"]]};
      }
    }
    var theta0 = v.theta0 * DEG, thetadot0 = v.thetadot0 * DEG;
    if (!(v.dt < v.t_max)) {
      var msg = "dt must be < t_max (got dt=" + pyRepr(v.dt) + ", t_max=" + pyRepr(v.t_max) + "); allowed range: 0 < dt < t_max";
      return {error: msg, fields: [["status", "Outcome", "invalid parameters"], ["error", "Error", msg]]};
    }
    var n = Math.floor(v.t_max / v.dt);
    var res = integrate(v.mu, v.g, [v.r0, v.rdot0, theta0, thetadot0], v.dt, n, v.threshold * v.r0);
    res.status = STATUSES[res.code];
    res.t_end = (res.m - 1) * v.dt;
    res.values = v;
    res.n = n;
    res.fields = readout(res, v, theta0, thetadot0);
    return res;
  }

  function readout(res, v, theta0, thetadot0) {
    var mu = v.mu, g = v.g, m = res.m;
    var e0 = energyAt(res, 0, mu, g), scale = e0 !== 0 ? Math.abs(e0) : 1, worst = 0;
    var rmin = Infinity, rmax = -Infinity;
    for (var i = 0; i < m; i++) {
      var r = res.r[i];
      if (r < rmin) rmin = r;
      if (r > rmax) rmax = r;
      var de = Math.abs(energyAt(res, i, mu, g) - e0);
      if (de > worst || de !== de) worst = de;
    }
    res.r_min = rmin; res.r_max = rmax;
    res.energy_drift = worst / scale;
    // sam.core.model.energy_bound: E0 / (g (mu - 1)) for mu > 1
    var bound = mu <= 1 ? Infinity : e0 / (g * (mu - 1)), verdict;
    res.energy_bound = bound;
    if (bound === Infinity) verdict = "no bound: for \u03bc \u2264 1 the energy does not confine r";
    else if (rmax <= bound) verdict = fmtG(bound, 6) + "\u00a0m; the largest r is within it (margin " + fmtG(bound - rmax, 3) + "\u00a0m)";
    else verdict = fmtG(bound, 6) + "\u00a0m; the largest r exceeds it by " + fmtG(rmax - bound, 3) + "\u00a0m";
    var drift = isFinite(res.energy_drift) ? fmtE(res.energy_drift, 3) : "undefined (the energy overflowed)";
    var fields = [
      ["status", "Outcome", res.status],
      ["t_end", "Run ends at", fmtF(res.t_end, 3) + "\u00a0s of the " + fmtG(v.t_max) + "\u00a0s asked"],
      ["message", "Paper's message", paperMessage(res.status, res.t_end, v.threshold, v.r0)],
      ["r_range", "Range of r", fmtG(rmin, 6) + "\u00a0m to " + fmtG(rmax, 6) + "\u00a0m"],
      ["energy_bound", "Energy bound on r", verdict],
      ["energy_drift", "Energy drift, max |E \u2212 E\u2080| / |E\u2080|", drift],
      ["points", "Grid points", fmtInt(m) + " (dt = " + fmtG(v.dt) + "\u00a0s)"]
    ].map(function (f) { return f[0] === "message" ? f : [f[0], f[1], powers(f[2])]; });
    // sam.core.integrate.warn_equilibrium: the paper's test, on the angle as given
    if ((theta0 === 0 && thetadot0 === 0) || theta0 === Math.PI) {
      fields.push(["warnings", "Warnings", "Unstable or stable equilibrium chosen as initial value (theta0=" +
        pyRepr(theta0) + ", thetadot0=" + pyRepr(thetadot0) + "). Results may be unintended."]);
    }
    return fields;
  }

  // ---- the paper's polar figure on a canvas ------------------------------------------
  function niceStep(span, target) {
    var raw = span / target, p = Math.pow(10, Math.floor(Math.log10(raw))), f = raw / p;
    return p * (f <= 1 ? 1 : f <= 2 ? 2 : f <= 2.5 ? 2.5 : f <= 5 ? 5 : 10);
  }

  var printing = false;

  // some direction of the zero-velocity curve lies inside the plot (it is drawn only then, as on the figure pages)
  function bounded(v) { return v.mu - Math.cos(v.theta0 * DEG) > 0; }

  function draw(canvas, res, v) {
    var cssW = canvas.clientWidth || 640, cssH = Math.round(cssW * 0.9);
    // The screen's pixel ratio (a 1-pixel orbit is Skia's fast hairline: ~10 ms for 80,000
    // points, against ~70 ms at twice the resolution); 3 while printing, for a sharp still.
    var ratio = printing ? 3 : (window.devicePixelRatio || 1);
    if (canvas.width !== Math.round(cssW * ratio) || canvas.height !== Math.round(cssH * ratio)) {
      canvas.width = Math.round(cssW * ratio);
      canvas.height = Math.round(cssH * ratio);
    }
    canvas.style.height = cssH + "px";
    var ctx = canvas.getContext("2d");
    ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
    ctx.fillStyle = "#fff";
    ctx.fillRect(0, 0, cssW, cssH);
    var font = Math.max(10, Math.min(14, cssW / 40));
    ctx.font = font + "px sans-serif";
    ctx.textAlign = "center";
    ctx.textBaseline = "middle";
    ctx.fillStyle = "#000";
    var title = ("SAM for \u03bc = " + fmtF(v.mu, 3) + ", r\u2080 = " + fmtF(v.r0, 3) + " m, \u03b8\u2080 = " +
      (v.theta0 > 0 ? "+" : "") + fmtF(v.theta0, 3) + "\u00b0, t\u2098\u2090\u2093 = " + fmtF(v.t_max, 2) + " s").replace(/-(?=\d)/g, "\u2212");
    if (res) res.title = title;  // a true minus, as the book writes it; kept for the browser test
    ctx.fillText(title, cssW / 2, font, cssW - 8);
    var top = 2.4 * font, pad = 3 * font;  // room below for the "0°" label (2.2 fonts cut it at 420 px)
    var R = Math.max(10, Math.min(cssW / 2 - pad, (cssH - top - pad) / 2));
    var cx = cssW / 2, cy = top + (cssH - top) / 2;
    if (res) res.view = {cx: cx, cy: cy, R: R, width: cssW, height: cssH, ratio: ratio};
    var drawable = res && !res.error && res.status !== "overflow";
    var rmax = drawable ? res.r_max : 1;
    var step = niceStep(rmax, 4), rtop = Math.ceil(rmax / step - 1e-9) * step;
    if (!(rtop > 0)) { step = 1; rtop = 1; }
    if (res) res.view.r_top = rtop;
    // grid: circles at the radius ticks, spokes every 45 degrees
    ctx.strokeStyle = "#b0b0b0";
    ctx.lineWidth = 0.8;
    for (var k = 1; k * step <= rtop * (1 + 1e-9); k++) {
      ctx.beginPath(); ctx.arc(cx, cy, R * k * step / rtop, 0, 2 * Math.PI); ctx.stroke();
    }
    ctx.fillStyle = "#333";
    for (var deg = 0; deg < 360; deg += 45) {
      // the paper's axes: zero at the bottom, counter-clockwise
      var phi = deg * DEG, ex = Math.sin(phi), ey = Math.cos(phi);
      ctx.beginPath(); ctx.moveTo(cx, cy); ctx.lineTo(cx + R * ex, cy + R * ey); ctx.stroke();
      ctx.fillText(thetaLabel(deg), cx + (R + 1.2 * font) * ex, cy + (R + 0.9 * font) * ey);
    }
    ctx.strokeStyle = "#000"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(cx, cy, R, 0, 2 * Math.PI); ctx.stroke();
    // radius ticks, along the 22.5-degree ray (between two spokes), and the axis label
    var lab = 22.5 * DEG, lx = Math.sin(lab), ly = Math.cos(lab);
    ctx.fillStyle = "#333";
    var decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9) + (step / Math.pow(10, Math.floor(Math.log10(step))) === 2.5 ? 1 : 0));
    for (k = 1; k * step <= rtop * (1 + 1e-9); k++) {
      var rr = R * k * step / rtop;
      ctx.fillText((k * step).toFixed(decimals), cx + rr * lx, cy + rr * ly);
    }
    ctx.textAlign = "left";
    ctx.fillText("r (m)", cx + (R + 0.6 * font) * lx + 0.6 * font, cy + (R + 0.6 * font) * ly + 0.6 * font);
    ctx.textAlign = "center";
    if (!drawable) {
      ctx.fillStyle = "#4d4d4d";
      ctx.fillText(res && res.error ? "invalid parameters" : "overflow: plotting abandoned", cx, cy);
      return;
    }
    var s = R / rtop, r = res.r, th = res.theta, m = res.m;
    // the energy bound of a start from rest (sam.core.figures.zero_velocity_radius, as the figure pages draw it):
    // r0 (mu - cos theta0) / (mu - cos theta), dashed grey, inside the plot only
    if (v.rdot0 === 0 && v.thetadot0 === 0 && bounded(v)) {
      ctx.save();
      ctx.beginPath(); ctx.arc(cx, cy, R, 0, 2 * Math.PI); ctx.clip();
      ctx.strokeStyle = "#737373"; ctx.lineWidth = 0.8; ctx.setLineDash([4, 3]);
      ctx.beginPath();
      var c0 = v.r0 * (v.mu - Math.cos(v.theta0 * DEG)), open = false;
      for (var j = 0; j <= 720; j++) {
        var a = -Math.PI + j * Math.PI / 360, den = v.mu - Math.cos(a), rb = den > 0 ? c0 / den : Infinity;
        if (!(rb <= 1.5 * rtop)) { open = false; continue; }
        var bx = cx - s * rb * Math.sin(a), by = cy + s * rb * Math.cos(a);
        if (open) ctx.lineTo(bx, by); else { ctx.moveTo(bx, by); open = true; }
      }
      ctx.stroke();
      ctx.restore();
      ctx.textAlign = "left"; ctx.fillStyle = "#4d4d4d";
      // the key in the bottom-left corner, on two lines (clear of the 0-degree label at the bottom's middle)
      ctx.fillText("dashed: energy bound", 4, cssH - 1.7 * font, cssW / 2 - 3 * font);
      ctx.fillText("(start from rest)", 4, cssH - 0.6 * font, cssW / 2 - 3 * font);
      ctx.textAlign = "center";
    }
    // the orbit: (-theta, r), the paper's colour and line width
    ctx.strokeStyle = "#ff0000"; ctx.lineWidth = 1;
    ctx.beginPath();
    ctx.moveTo(cx - s * r[0] * Math.sin(th[0]), cy + s * r[0] * Math.cos(th[0]));
    var px = NaN, py = NaN;
    for (var i = 1; i < m; i++) {
      var x = cx - s * r[i] * Math.sin(th[i]), y = cy + s * r[i] * Math.cos(th[i]);
      // skip a point within half a pixel of the last one drawn (at 1 ms steps most are):
      // the same picture, a third fewer segments to rasterise
      if (Math.abs(x - px) + Math.abs(y - py) < 0.5 && i < m - 1) continue;
      ctx.lineTo(x, y); px = x; py = y;
    }
    ctx.stroke();
  }

  // ---- the widgets ----------------------------------------------------------------
  function Explorer(root) {
    var cfg = JSON.parse(root.getAttribute("data-sam-explorer"));
    this.root = root;
    this.cfg = cfg;
    this.specs = cfg.sliders;
    this.canvas = root.querySelector("canvas.sam-js-figure");
    this.table = root.querySelector("table.sam-js-readout");
    this.updates = 0;
    this.last = null;
    var self = this;
    this.specs.forEach(function (s) {
      var range = root.querySelector("input[type=range][data-name='" + s.name + "']");
      var box = root.querySelector("input[type=number][data-name='" + s.name + "']");
      s.range = range; s.box = box;
      range.addEventListener("input", function () {
        box.value = s.options ? String(s.options[+range.value]) : range.value;
        self.update();
      });
      box.addEventListener("change", function () {
        var x = parseFloat(box.value);
        if (isFinite(x)) range.value = s.options ? String(nearest(s.options, x)) : String(x);
        self.update();
      });
    });
    var redraw = function () { if (self.last) draw(self.canvas, self.last, self.last.values || self.values()); };
    if (window.ResizeObserver) new ResizeObserver(redraw).observe(this.canvas);
    else window.addEventListener("resize", redraw);
    var forPrint = function (on) { printing = on; redraw(); };
    window.addEventListener("beforeprint", function () { forPrint(true); });
    window.addEventListener("afterprint", function () { forPrint(false); });
    if (window.matchMedia) {
      var mq = window.matchMedia("print");
      if (mq.addEventListener) mq.addEventListener("change", function (e) { forPrint(e.matches); });
    }
    root.classList.add("sam-js-ready");
    this.update();
  }

  function nearest(options, x) {
    var best = 0;
    for (var i = 1; i < options.length; i++) if (Math.abs(options[i] - x) < Math.abs(options[best] - x)) best = i;
    return best;
  }

  Explorer.prototype.values = function () {
    var v = {g: this.cfg.g};
    this.specs.forEach(function (s) {
      var t = s.box.value.trim();
      v[s.name] = t === "" ? NaN : Number(t);
    });
    return v;
  };

  /** Read the number boxes, integrate, draw, rewrite the readout; returns the run. */
  Explorer.prototype.update = function () {
    var v = this.values(), res = run(v, this.specs);
    res.values = v;
    draw(this.canvas, res, v);
    var rows = res.fields.map(function (f) {
      return '<tr data-field="' + f[0] + '"><th>' + esc(f[1]) + '</th><td class="sam-value">' + esc(f[2]) + "</td></tr>";
    });
    this.table.innerHTML = "<tbody>" + rows.join("") + "</tbody>";
    res.readout = {};
    res.fields.forEach(function (f) { res.readout[f[0]] = f[2]; });
    this.last = res;
    this.updates += 1;
    window.samExplorer.last = res;
    window.samExplorer.updates += 1;
    return res;
  };

  function esc(s) {
    return String(s).replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;").replace(/"/g, "&quot;");
  }

  window.samExplorer = {last: null, updates: 0, explorers: [], run: run, integrate: integrate,
                        format: {g: fmtG, e: fmtE, f: fmtF, repr: pyRepr, int: fmtInt, powers: powers,
                                 number: numberUnicode, thetaLabel: thetaLabel}};

  function start() {
    var roots = document.querySelectorAll(".sam-static-explorer");
    for (var i = 0; i < roots.length; i++) {
      if (!roots[i].samExplorer) {
        roots[i].samExplorer = new Explorer(roots[i]);
        window.samExplorer.explorers.push(roots[i].samExplorer);
      }
    }
  }
  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
