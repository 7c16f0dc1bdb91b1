/* vdlab web app: a callback request the server refuses is answered in the page, never silently.

   The server refuses a request before any callback reads it (413: a value too long, too many values, nested too
   deep; 400: a request that fits no callback; see vdlab/app/limits.py and main.py), and Dash's renderer shows such
   an answer only in its developer tools, so that the screen would simply not answer. This script watches the
   answers to /_dash-update-component: a refusal shows its reason (which names the field) in an alert at the top
   of the page, until a later request for the same outputs is answered. */
(function () {
  "use strict";

  var BOX_ID = "request-refused";
  var refusedFor = null;  // the outputs of the request last refused

  function box() {
    var el = document.getElementById(BOX_ID);
    if (!el) {
      el = document.createElement("div");
      el.id = BOX_ID;
      el.setAttribute("role", "alert");
      el.className = "note note-error";
      document.body.appendChild(el);  // outside the page Dash renders: React never replaces it
    }
    return el;
  }

  function show(status, text) {
    var el = box();
    var reason = String(text || "").replace(/^\d{3}:\s*/, "").slice(0, 400);
    el.textContent = "The server refused this action (" + status + "): " + (reason || "no reason given") +
      ". Nothing was changed.";
    el.hidden = false;
  }

  function clear() {
    var el = document.getElementById(BOX_ID);
    if (el) { el.hidden = true; el.textContent = ""; }
  }

  function outputOf(init) {
    try { return JSON.parse(init && init.body).output; } catch (e) { return null; }
  }

  var original = window.fetch;
  if (!original) return;
  window.fetch = function (resource, init) {
    var url = typeof resource === "string" ? resource : (resource && resource.url) || "";
    var promise = original.apply(this, arguments);
    if (url.indexOf("_dash-update-component") < 0) return promise;
    var output = outputOf(init);
    return promise.then(function (response) {
      if (response.status === 413 || response.status === 400 || response.status >= 500) {
        refusedFor = output;
        response.clone().text().then(function (text) { show(response.status, text); }, function () {
          show(response.status, "");
        });
      } else if (response.ok && refusedFor !== null && output === refusedFor) {
        refusedFor = null;
        clear();
      }
      return response;
    });
  };
})();
