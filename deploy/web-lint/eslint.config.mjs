// ESLint for the page's ES modules (web/) and their node tests (tests/web/): the recommended
// rules, plus those that keep the modules plain (no var, === only, no unused names). deploy/
// setup.sh copies this file beside its npm install so that the imports below resolve; the file
// patterns are relative to the repository root, where deploy/test.sh runs it.
import js from "@eslint/js";
import globals from "globals";

export default [
  { ignores: ["web/vendor/**"] },
  js.configs.recommended,
  {
    files: ["web/**/*.js"],
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: globals.browser },
  },
  {
    files: ["tests/web/**/*.mjs"],
    languageOptions: { ecmaVersion: 2022, sourceType: "module", globals: globals.node },
  },
  {
    rules: {
      "no-var": "error",
      "prefer-const": "error",
      eqeqeq: ["error", "always"],
      "no-unused-vars": ["error", { args: "after-used", argsIgnorePattern: "^_" }],
      "no-shadow": "error",
    },
  },
];
