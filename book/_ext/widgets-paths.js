// Tell RequireJS where the Jupyter widgets' HTML manager lives inside the built book, so that the
// fonts its stylesheets name are loaded from _static/vendor/html-manager and not from a CDN.
(function () {
  var here = document.currentScript.src;
  var base = here.substring(0, here.lastIndexOf("/") + 1) + "html-manager";
  window.require.config({ paths: { "@jupyter-widgets/html-manager/dist": base } });
})();
