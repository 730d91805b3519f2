// flue report's self-test, loaded by index.html?selftest (the tests open the
// report in headless Chromium and read the verdict with --dump-dom): waits for
// the wall's tiles, checks every defect has a mark on the wall (those on it)
// and a table row, chooses a row and checks the viewer moved to its defect,
// and collects the page's errors. Writes "FLUE-SELFTEST {json}" into #selftest.
(function () {
  'use strict';
  var V = window.FLUE_REPORT_VIEW, R = window.FLUE_REPORT;
  var out = document.createElement('pre');
  out.id = 'selftest';
  document.body.appendChild(out);
  var verdict = { checks: {}, notes: [] };
  function finish() {
    // Draw the final view now: in virtual time Chromium may capture a
    // screenshot before its next animation frame.
    if (V.viewer) {
      V.viewer.viewport.update();
      V.viewer.world.update();
      V.viewer.world.draw();
    }
    verdict.errors = window.FLUE_ERRORS.slice();
    verdict.ok = verdict.errors.length === 0 && Object.keys(verdict.checks).every(function (k) {
      return verdict.checks[k] === true;
    });
    out.textContent = 'FLUE-SELFTEST ' + JSON.stringify(verdict);
  }
  // Polls `test` every 50 ms for up to `ms`; the (virtual) time each wait took
  // goes into the verdict's `waits_ms`, for a failure to explain itself.
  verdict.waits_ms = [];
  function waitFor(test, ms, then) {
    var start = Date.now();
    (function poll() {
      var ok = test();
      if (ok || Date.now() - start > ms) {
        verdict.waits_ms.push(Date.now() - start);
        then(ok);
      } else {
        setTimeout(poll, 50);
      }
    })();
  }
  function rowsAndMarks() {
    var onWall = R.defects.filter(function (d) { return d.on_wall; });
    verdict.defects = R.defects.length;
    verdict.marks = document.querySelectorAll('#viewer .mark').length;
    verdict.rows = document.querySelectorAll('#defect-table tbody tr').length;
    verdict.checks.every_defect_has_a_row = R.defects.every(function (d) {
      return !!document.querySelector('#defect-table tbody tr[data-id="' + d.id + '"]');
    });
    verdict.checks.every_defect_on_the_wall_has_a_mark = onWall.every(function (d) {
      var m = document.getElementById('mark-' + d.id);
      return !!m && !!m.closest('#viewer');
    });
    verdict.checks.defects_off_the_wall_say_so = R.defects.every(function (d) {
      if (d.on_wall) return true;
      var row = document.querySelector('#defect-table tbody tr[data-id="' + d.id + '"]');
      return !!row && /outside the wall|no wall/.test(row.textContent) && !document.getElementById('mark-' + d.id);
    });
    return onWall;
  }
  // The table's filter and sort, through its controls.
  function tableControls() {
    var rows = function () {
      return Array.prototype.map.call(document.querySelectorAll('#defect-table tbody tr'), function (tr) {
        return Number(tr.dataset.id);
      });
    };
    var severity = document.getElementById('filter-severity');
    var top = Math.max.apply(null, R.defects.map(function (d) { return d.severity; }));
    severity.value = String(top);
    severity.dispatchEvent(new Event('input'));
    var shown = rows();
    verdict.checks.severity_filter_shows_only_the_worst = shown.length > 0 &&
      shown.length === R.defects.filter(function (d) { return d.severity >= top; }).length;
    severity.value = '1';
    severity.dispatchEvent(new Event('input'));
    var button = document.querySelector('#defect-table th button[data-key="severity"]');
    button.click();
    button.click();  // descending
    var order = rows().map(function (id) {
      return R.defects.filter(function (d) { return d.id === id; })[0].severity;
    });
    verdict.checks.sorting_by_severity_puts_the_worst_first = order.length === R.defects.length &&
      order.every(function (s, i) { return i === 0 || order[i - 1] >= s; }) &&
      button.parentNode.getAttribute('aria-sort') === 'descending';
  }
  if (R.defects.length) tableControls();
  if (!V.viewer) {
    rowsAndMarks();
    verdict.checks.no_wall_is_said = /no wall/i.test(document.getElementById('viewer').textContent);
    finish();
    return;
  }
  var viewer = V.viewer;
  waitFor(function () {
    var w = viewer.world;
    // Step the viewer here too: in virtual time Chromium runs animation frames
    // rarely, and the tiles OpenSeadragon asks for each frame took ~6 s of
    // virtual time (idle machine) to 30 s (loaded CI, no verdict) without this.
    viewer.viewport.update();
    w.update();
    w.draw();
    if (w.getItemCount() < V.layers) return false;
    for (var i = 0; i < w.getItemCount(); ++i) if (!w.getItemAt(i).getFullyLoaded()) return false;
    return document.querySelectorAll('#viewer .mark').length > 0 || !R.defects.some(function (d) { return d.on_wall; });
  }, 30000, function (loaded) {
    verdict.checks.tiles_loaded = loaded && V.tilesLoaded > 0;
    verdict.tiles = V.tilesLoaded;
    var onWall = rowsAndMarks();
    if (!onWall.length) { finish(); return; }
    // The defect farthest from the view's centre, so that choosing it must move the view.
    var centre = viewer.viewport.getCenter(true), zoom = viewer.viewport.getZoom(true);
    var far = onWall.slice().sort(function (a, b) {
      var da = Math.hypot(a.px[0] / R.wall.width_px - centre.x, a.px[1] / R.wall.width_px - centre.y);
      var db = Math.hypot(b.px[0] / R.wall.width_px - centre.x, b.px[1] / R.wall.width_px - centre.y);
      return db - da;
    })[0];
    var row = document.querySelector('#defect-table tbody tr[data-id="' + far.id + '"]');
    row.click();
    // The view's animation settles. Headless Chromium in virtual time draws
    // frames rarely, so the springs (timed by the clock) are also stepped here.
    var offTarget = function () {
      viewer.viewport.update();
      var now = viewer.viewport.getCenter(true), t = V.target;
      return t ? Math.hypot(now.x - t.x, now.y - t.y) : Infinity;
    };
    waitFor(function () { return offTarget() < 0.02 * viewer.viewport.getBounds(true).width; }, 10000, function () {
      var now = viewer.viewport.getCenter(true);
      verdict.clicked = { id: far.id, moved_vp: Math.hypot(now.x - centre.x, now.y - centre.y),
        off_target_vp: offTarget(), zoom_before: zoom, zoom_after: viewer.viewport.getZoom(true) };
      verdict.checks.row_click_moves_the_viewer_to_the_defect =
        offTarget() < 0.05 * viewer.viewport.getBounds(true).width && verdict.clicked.moved_vp > 0 &&
        verdict.clicked.zoom_after > zoom;
      verdict.checks.row_click_shows_the_detail =
        document.getElementById('detail-heading').textContent.indexOf('Defect ' + far.id) === 0;
      verdict.checks.mark_selected =
        document.getElementById('mark-' + far.id).classList.contains('selected');
      // And back: a press and release on another mark selects its row.
      var other = onWall.filter(function (d) { return d.id !== far.id; })[0];
      if (other) {
        var mark = document.getElementById('mark-' + other.id), box = mark.getBoundingClientRect();
        var at = { bubbles: true, cancelable: true, pointerId: 1, pointerType: 'mouse', isPrimary: true,
          button: 0, clientX: box.left + box.width / 2, clientY: box.top + box.height / 2 };
        at.buttons = 1;
        mark.dispatchEvent(new PointerEvent('pointerdown', at));
        at.buttons = 0;
        mark.dispatchEvent(new PointerEvent('pointerup', at));
        var row = document.querySelector('#defect-table tbody tr[data-id="' + other.id + '"]');
        verdict.checks.mark_click_selects_its_row = !!row && row.classList.contains('selected');
      }
      finish();
    });
  });
})();
