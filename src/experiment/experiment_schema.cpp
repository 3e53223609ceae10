// experiments/schema.json: the properties from the declarations (SchemaOut), the value kinds
// they refer to ($defs) written here.
#include "experiment/experiment_fields.hpp"

namespace vsrobust {

using nlohmann::json;

namespace {
// The value kinds the properties refer to ($ref): a distribution, a 3-vector, a 3x3 matrix,
// the form (7) of a calibration matrix.
json experiment_schema_defs() {
  return json::parse(R"json({
 "distribution": {
  "title": "D, a sampled quantity",
  "description": "A quantity drawn once per trial. One of: a number (fixed, not sampled); {\"dist\": \"uniform\", \"min\", \"max\"} (min <= max); {\"dist\": \"loguniform\", \"min\", \"max\"} (0 < min <= max; uniform in log); {\"dist\": \"normal\", \"mean\", \"sd\"} (sd > 0), optionally truncated to [\"min\", \"max\"] (min < max), by inverse-CDF sampling between the truncation points; {\"values\": [numbers]} (a non-empty list: an axis of the grid sampler, a uniform choice among the values for the other samplers). Every value the distribution can take must lie in the key's admissible range, so a normal distribution of a bounded quantity must be truncated to that range. The unit is that of the key. Whether a quantity is sampled decides whether it is a dimension of the lhs/sobol/grid design.",
  "oneOf": [
   {
    "title": "fixed",
    "type": "number"
   },
   {
    "title": "uniform or loguniform",
    "type": "object",
    "properties": {
     "dist": {
      "type": "string",
      "enum": [
       "uniform",
       "loguniform"
      ],
      "description": "uniform: u in [min, max]; loguniform: exp of a uniform in [ln min, ln max]"
     },
     "min": {
      "type": "number",
      "description": "lower end (unit of the key); > 0 for loguniform"
     },
     "max": {
      "type": "number",
      "description": "upper end (unit of the key), >= min; > 0 for loguniform"
     }
    },
    "required": [
     "dist",
     "min",
     "max"
    ],
    "additionalProperties": false,
    "if": {
     "properties": {
      "dist": {
       "const": "loguniform"
      }
     }
    },
    "then": {
     "properties": {
      "min": {
       "exclusiveMinimum": 0
      },
      "max": {
       "exclusiveMinimum": 0
      }
     }
    }
   },
   {
    "title": "normal",
    "type": "object",
    "properties": {
     "dist": {
      "type": "string",
      "enum": [
       "normal"
      ],
      "description": "Gaussian"
     },
     "mean": {
      "type": "number",
      "description": "mean (unit of the key)"
     },
     "sd": {
      "type": "number",
      "exclusiveMinimum": 0,
      "description": "standard deviation (unit of the key), > 0"
     },
     "min": {
      "type": "number",
      "description": "optional lower truncation point (unit of the key), < max"
     },
     "max": {
      "type": "number",
      "description": "optional upper truncation point (unit of the key), > min"
     }
    },
    "required": [
     "dist",
     "mean",
     "sd"
    ],
    "additionalProperties": false
   },
   {
    "title": "values",
    "type": "object",
    "properties": {
     "values": {
      "type": "array",
      "minItems": 1,
      "items": {
       "type": "number"
      },
      "description": "the admissible values (unit of the key): a grid axis, or a uniform choice"
     }
    },
    "required": [
     "values"
    ],
    "additionalProperties": false
   }
  ]
 },
 "vector3": {
  "title": "3-vector",
  "description": "an array of 3 numbers",
  "type": "array",
  "items": {
   "type": "number"
  },
  "minItems": 3,
  "maxItems": 3
 },
 "matrix3": {
  "title": "3x3 matrix",
  "description": "a 3x3 matrix as an array of 3 rows, each an array of 3 numbers",
  "type": "array",
  "items": {
   "$ref": "#/$defs/vector3"
  },
  "minItems": 3,
  "maxItems": 3
 },
 "calibration_matrix": {
  "description": "the form (7) of a calibration matrix: upper triangular, last row exactly [0, 0, 1], positive diagonal A11 = alpha > 0 and A22 = beta / sin phi > 0 (px)",
  "prefixItems": [
   {
    "prefixItems": [
     {
      "exclusiveMinimum": 0
     }
    ]
   },
   {
    "prefixItems": [
     {
      "const": 0
     },
     {
      "exclusiveMinimum": 0
     }
    ]
   },
   {
    "prefixItems": [
     {
      "const": 0
     },
     {
      "const": 0
     },
     {
      "const": 1
     }
    ]
   }
  ]
 }
})json");
}
}  // namespace

json experiment_schema() {
  Experiment defaults;
  decl::SchemaOut out;
  decl::fields(out, defaults);
  json s = out.result();
  json schema = {
      {"$schema", "https://json-schema.org/draft/2020-12/schema"},
      {"title", "vsrobust experiment file"},
      {"description",
       "A Monte-Carlo robustness sweep of the quaternion visual servo controller of Hu, Gans and "
       "Dixon "
       "(2010) under camera calibration error. Every key is optional and has a default (the "
       "`default` of "
       "each property is what `vsrobust validate` fills in); unknown keys are errors. Quantities "
       "marked "
       "as distributions (#/$defs/distribution) are sampled once per trial. Generated by `vsrobust "
       "schema` from the declarations of src/experiment/experiment_fields.hpp; rules that relate "
       "several keys "
       "(dt <= t_max, the scene as seen from the desired pose, ...) are checked by `vsrobust "
       "validate`."}};
  schema.update(s);
  schema["$defs"] = experiment_schema_defs();
  return schema;
}

}  // namespace vsrobust
