openapi: 3.1.0
info:
  title: swatchd
  version: 0.1.0
  summary: glTF material swatches, one sphere per material and index of refraction.
  description: |
    Upload a glTF asset; get, for each material, a sphere swatch per IOR value, rendered with
    Vulkan compute (lavapipe on CPU). The material model is glTF 2.0 metallic-roughness with
    KHR_materials_ior, KHR_materials_specular, KHR_materials_emissive_strength,
    KHR_materials_unlit, KHR_materials_transmission, KHR_materials_volume,
    KHR_materials_dispersion, KHR_materials_clearcoat, KHR_materials_iridescence,
    KHR_materials_sheen and KHR_texture_transform; these may appear in `extensionsRequired`.
    Every value they carry is validated against the extension's schema and refused (422
    `invalid_gltf`, with the JSON `pointer` of the field), never clamped. Required extensions
    that change the look and are not drawn (KHR_materials_pbrSpecularGlossiness,
    KHR_materials_anisotropy, KHR_materials_diffuse_transmission, KHR_texture_basisu,
    EXT_texture_webp, unknown ones) are 422 `unsupported_extension`; required extensions that
    only concern meshes, instancing, lights, animation, material variants or metadata
    (KHR_draco_mesh_compression, EXT_meshopt_compression, KHR_mesh_quantization,
    EXT_mesh_gpu_instancing, KHR_lights_punctual, KHR_materials_variants, KHR_animation_pointer,
    KHR_xmp_json_ld, KHR_xmp) are ignored with the warning `required_extension_ignored`.
    Spec conflicts that still render are warnings with stable codes (`ior_with_unlit`,
    `dispersion_without_volume`, `ior_zero_with_volume`, ...), and a texture whose image is not in
    the upload is dropped from its material with `texture_missing`. Every error is
    application/problem+json (RFC 9457) with a stable `code`.
  license:
    name: see README
    url: https://example.invalid/see-the-repository-readme
servers:
  - url: http://127.0.0.1:8080
paths:
  /v1/swatches:
    post:
      summary: Render swatches of the uploaded asset's materials
      operationId: renderSwatches
      description: |
        Answers are content-addressed: the strong `ETag` is the SHA-256 of every uploaded byte, the
        normalised options and the renderer's version, so the same request gets the same tag (and
        the same bytes) on any replica of one build. A repeat is served from the result cache
        (`Swatch-Cache: hit`); `If-None-Match` with the tag answers 304 without rendering.
      parameters:
        - name: Accept
          in: header
          description: "With `format=auto`: the image types the client takes, with q-values (RFC 9110, 12.5.1)."
          schema: {type: string, example: "image/avif,image/webp,*/*;q=0.8"}
        - name: If-None-Match
          in: header
          description: ETags of answers the client holds; one naming this request's answers 304.
          schema: {type: string}
        - name: ior
          in: query
          description: |
            Comma list. Each entry is a number, 0 (the KHR_materials_ior infinite-IOR mode:
            Fresnel exactly 1) or finite and >= 1, or the word `material` for the material's own
            KHR_materials_ior (1.5 when absent). Columns of the sheet, in this order.
          schema: {type: string, default: material, example: "1.0,1.33,1.5,2.42"}
        - name: material
          in: query
          description: Comma list of material indices or exact names; rows of the sheet, in this order. Default all, in glTF order.
          schema: {type: string, example: "0,Glass"}
        - name: size
          in: query
          description: Edge of one swatch in pixels.
          schema: {type: integer, minimum: 16, maximum: 2048, default: 256}
        - name: environment
          in: query
          description: |
            `studio` (procedural studio, default), `white` (uniform radiance 1, the furnace),
            `sky` (the shared peer-comparison scene), the file stem of a .hdr/.exr in the
            server's --env-dir, or `upload` with a multipart part named `environment`.
          schema: {type: string, pattern: "^[A-Za-z0-9_-]{1,64}$", default: studio}
        - name: environment_rotation
          in: query
          description: |
            Degrees the environment turns about +Y, like three.js's `scene.environmentRotation.y`:
            90 takes a light at +Z (towards the camera) to +X; 0 and 360 render the same, 180
            moves a light from left to right. Maps are read in the Khronos sample viewer's
            convention (u = 0.5 looks along +X). A finite number; NaN or infinity is a 422.
          schema: {type: number, minimum: -360, maximum: 360, default: 0}
        - name: background
          in: query
          description: |
            `checker` (a neutral checkerboard plane behind the sphere), `pattern` (a high-contrast
            coloured test card on the same plane, for judging refraction: which way is up, how far
            lines bend), `environment`, `transparent` (alpha 0), or `#rrggbb` (a display colour,
            exact in the PNG; write # as %23).
          schema:
            type: string
            default: checker
            anyOf:
              - enum: [checker, pattern, environment, transparent]
              - pattern: "^#[0-9A-Fa-f]{6}$"
            example: "#ffffff"
        - name: tonemap
          in: query
          description: Display transform before the piecewise sRGB encoding (every format but `exr`).
          schema: {type: string, enum: [pbr-neutral, aces, none], default: pbr-neutral}
        - name: format
          in: query
          description: |
            The encoding. `png`, `webp`, `jpeg` and `avif` are tone-mapped 8-bit sRGB: `png`
            lossless; `webp` lossless (every byte, through libwebp) unless `webp_quality` is
            given; `avif` lossy at `avif_quality` (libheif's AV1 encoder); `jpeg` at
            `jpeg_quality`, opaque backgrounds only (with `background=transparent` it is a 422 naming `format`).
            `webp`, `avif` and `png` carry alpha only with `background=transparent`. `exr`: linear
            scene-referred half-float RGBA, no tone mapping. `auto`: png, webp, avif or jpeg as
            the `Accept` header prefers (q-values; a type named outright beats `image/*` and
            `*/*`; png when nothing fits; never jpeg for a transparent background); the answer
            then carries `Vary: Accept`. The sheet and every image of `layout=json` use it.
          schema: {type: string, enum: [png, exr, webp, jpeg, avif, auto], default: png}
        - name: webp_quality
          in: query
          description: "`format=webp` (or `auto` choosing webp): lossy at this quality, 1 (smallest) to 100. Without it WebP is lossless."
          schema: {type: integer, minimum: 1, maximum: 100}
        - name: jpeg_quality
          in: query
          description: "`format=jpeg` (or `auto` choosing jpeg): the JPEG quality, 1 (smallest) to 100 (libjpeg's scale)."
          schema: {type: integer, minimum: 1, maximum: 100, default: 90}
        - name: avif_quality
          in: query
          description: "`format=avif` (or `auto` choosing avif): the AVIF quality, 1 (smallest) to 100 (libheif's scale)."
          schema: {type: integer, minimum: 1, maximum: 100, default: 90}
        - name: png_compression
          in: query
          description: "PNG only: the deflate effort, 0 (stored) to 12 (smallest); 1, the fastest, is the default. Lossless at every level."
          schema: {type: integer, minimum: 0, maximum: 12, default: 1}
        - name: layout
          in: query
          description: |
            `sheet`: one image, rows = materials, columns = IORs, each cell size x size (grid
            also in the Swatch-Grid-* headers). `json`: a manifest with each swatch as base64.
          schema: {type: string, enum: [sheet, json], default: sheet}
        - name: model
          in: query
          description: |
            `physical`: energy-conserving layering (diffuse weighted by 1 - specular*E(mu),
            multiple-scattering compensation). `gltf`: Appendix B of glTF 2.0 as written.
          schema: {type: string, enum: [physical, gltf], default: physical}
        - name: strict
          in: query
          description: |
            `true` turns every warning (asset warnings and each swatch's material warnings, e.g.
            `required_extension_ignored`, `dispersion_without_volume`, `texture_missing`,
            `image_missing`) into a 422 `strict_warning` naming their codes.
          schema: {type: string, enum: ["true", "false"], default: "false"}
        - name: timeout_ms
          in: query
          description: |
            Milliseconds this request may wait in the render queue and render, counted once the
            body has been read; capped by (and by default) the server's `--render-deadline-ms`.
            Past it: 503 `deadline_exceeded` with Retry-After.
          schema: {type: integer, minimum: 1, maximum: 3600000}
        - name: quality
          in: query
          description: "Preset of the speed/accuracy ladder (fastest first); GET /v1/info lists their parameters; docs/quality.md their measured cost and error. `draft` is deprecated: an alias of `preview` (same parameters and images), kept so that existing requests work; the manifest's `quality.deprecated` says so."
          schema: {type: string, enum: [draft, preview, balanced, final, reference], default: preview}
        - name: integrator
          in: query
          description: Overrides the preset's lighting integral.
          schema: {type: string, enum: [split-sum, monte-carlo]}
        - name: lighting
          in: query
          description: "Split sum only: `full` (two prefiltered levels blended, irradiance map) or `draft` (nearest level, spherical-harmonic irradiance)."
          schema: {type: string, enum: [full, draft]}
        - name: samples
          in: query
          description: Monte Carlo samples per pixel (an exact count; disables the reference's convergence rule).
          schema: {type: integer, minimum: 1, maximum: 16384}
        - name: aa
          in: query
          description: "Split sum: 1 = analytic silhouette coverage, n = n x n samples in silhouette pixels."
          schema: {type: integer, minimum: 1, maximum: 8}
        - name: env_width
          in: query
          description: Width of the environment's level 0 (the map is downsampled to it).
          schema: {type: integer, minimum: 16, maximum: 4096}
        - name: prefilter_samples
          in: query
          schema: {type: integer, minimum: 1, maximum: 4096}
        - name: specular_levels
          in: query
          schema: {type: integer, minimum: 2, maximum: 8}
        - name: bounces
          in: query
          description: "Transmission: interior chords traced through the ball (the energy still inside after the last one is left out and reported per swatch as `transmission_truncated`). Presets: draft 16, preview 32, final 64, reference 128."
          schema: {type: integer, minimum: 1, maximum: 256}
        - name: transmission_samples
          in: query
          description: "Split sum: paths per shading point through a rough transmissive ball (rounded down to a power of two; a smooth ball needs one). Presets: draft 4, preview 16."
          schema: {type: integer, minimum: 1, maximum: 64}
        - name: precision
          in: query
          description: Monte Carlo arithmetic and accumulation (fp64 needs shaderFloat64).
          schema: {type: string, enum: [fp32, fp64]}
        - name: seed
          in: query
          description: Monte Carlo sequence seed; the same request and seed give bit-identical output.
          schema: {type: integer, minimum: 0, maximum: 2147483647, default: 1}
      requestBody: {$ref: "#/components/requestBodies/Upload"}
      responses:
        "200":
          description: The sheet (or the single swatch), or the JSON manifest.
          headers:
            Server-Timing: {description: "parse, render, tonemap and encode durations (ms)", schema: {type: string}}
            Swatch-Grid-Rows: {schema: {type: integer}}
            Swatch-Grid-Columns: {schema: {type: integer}}
            Swatch-Cell-Size: {schema: {type: integer}}
            Swatch-Iors: {description: the resolved IOR of each column, schema: {type: string}}
            Swatch-Materials: {description: the material index of each row, schema: {type: string}}
            Swatch-Warnings: {description: "stable warning codes, comma-separated", schema: {type: string}}
            Swatch-Quality: {description: the preset name (+custom when knobs override it), schema: {type: string}}
            Swatch-Samples: {description: Monte Carlo samples per pixel taken (1 for split sum), schema: {type: integer}}
            Swatch-Variants: {description: number of shader variants (feature sets) the request rendered with, schema: {type: integer}}
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {description: "`private, no-cache`: keep it, revalidate with If-None-Match", schema: {type: string}}
            Swatch-Cache: {description: "`hit` (from the result cache) or `miss` (rendered now)", schema: {type: string, enum: [hit, miss]}}
            Vary: {$ref: "#/components/headers/VaryAccept"}
          content:
            image/png: {schema: {type: string, format: binary}}
            image/webp: {schema: {type: string, format: binary}}
            image/avif: {schema: {type: string, format: binary}}
            image/jpeg: {schema: {type: string, format: binary}}
            image/x-exr: {schema: {type: string, format: binary}}
            application/json:
              schema: {$ref: "#/components/schemas/Manifest"}
        "304":
          description: If-None-Match named this request's answer; nothing was rendered.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Vary: {$ref: "#/components/headers/VaryAccept"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {description: "request target over 8192 bytes (cpp-httplib's fixed limit), e.g. an ior list far over max_ior_values", $ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "416": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "503": {$ref: "#/components/responses/Problem"}
  /v1/jobs:
    post:
      summary: Render in the background; poll for the result
      operationId: submitJob
      description: |
        Takes exactly the query parameters of `renderSwatches` (POST /v1/swatches) and its body.
        The options, the media type and the size are checked at once (their problems are answered
        here, as /v1/swatches would); what only rendering finds (an invalid glTF, a missing
        resource) fails the job, and its result is then that problem. Jobs render through the same
        scheduler, admission and limits as /v1/swatches, behind the same result cache. The store
        is bounded in jobs and bytes; finished jobs are kept for a time to live, then 404. A
        stopping server (SIGTERM) takes no new jobs and runs the queued and running ones within
        its drain grace.
      parameters:
        - name: Accept
          in: header
          description: "With `format=auto`: decides the result's format at submission."
          schema: {type: string}
      requestBody: {$ref: "#/components/requestBodies/Upload"}
      responses:
        "202":
          description: Queued.
          headers:
            Location: {description: "/v1/jobs/{id}", schema: {type: string}}
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "400": {$ref: "#/components/responses/Problem"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "411": {$ref: "#/components/responses/Problem"}
        "413": {$ref: "#/components/responses/Problem"}
        "414": {$ref: "#/components/responses/Problem"}
        "415": {$ref: "#/components/responses/Problem"}
        "416": {$ref: "#/components/responses/Problem"}
        "422": {$ref: "#/components/responses/Problem"}
        "503": {description: "`busy`: the job store is full (Retry-After); `not_ready`: the server is stopping or no worker is up", $ref: "#/components/responses/Problem"}
  /v1/jobs/{id}:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      summary: The status of a job
      operationId: getJob
      responses:
        "200":
          description: The job.
          content:
            application/json:
              schema: {$ref: "#/components/schemas/Job"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {description: "`not_found`: never submitted here, or finished and expired; the detail names the id", $ref: "#/components/responses/Problem"}
    delete:
      summary: Cancel a job
      operationId: cancelJob
      description: |
        A queued job never runs; a running one is rendered to its end but its result is dropped
        (status `cancelled`). A finished job is left as it is. Answers 204 either way.
      responses:
        "204": {description: Cancelled (or already finished).}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Problem"}
  /v1/jobs/{id}/result:
    parameters:
      - $ref: "#/components/parameters/JobId"
    get:
      summary: The result of a finished job
      operationId: getJobResult
      description: |
        Done: exactly the bytes, Content-Type, ETag and Swatch-* headers POST /v1/swatches answers
        for the same request. Failed: the job's problem, with the status /v1/swatches would have
        answered. Queued or running: 409 `job_not_done` with Retry-After (409, not 425: 425 is
        about TLS early data); cancelled: 409 `job_cancelled`.
      parameters:
        - name: If-None-Match
          in: header
          description: The result's ETag answers 304.
          schema: {type: string}
      responses:
        "200":
          description: The sheet, the swatch or the manifest, as /v1/swatches answers it.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
            Cache-Control: {description: "`private, no-cache`", schema: {type: string}}
          content:
            image/png: {schema: {type: string, format: binary}}
            image/webp: {schema: {type: string, format: binary}}
            image/avif: {schema: {type: string, format: binary}}
            image/jpeg: {schema: {type: string, format: binary}}
            image/x-exr: {schema: {type: string, format: binary}}
            application/json:
              schema: {$ref: "#/components/schemas/Manifest"}
        "304":
          description: If-None-Match named the result.
          headers:
            ETag: {$ref: "#/components/headers/ETag"}
        "401": {$ref: "#/components/responses/Unauthorized"}
        "404": {$ref: "#/components/responses/Problem"}
        "409":
          description: "`job_not_done` (queued or running; Retry-After) or `job_cancelled`"
          headers:
            Retry-After: {description: seconds until the next poll, schema: {type: integer}}
          content:
            application/problem+json:
              schema: {$ref: "#/components/schemas/Problem"}
        "422": {description: "the job failed: its problem", $ref: "#/components/responses/Problem"}
        "500": {description: "the job failed: its problem", $ref: "#/components/responses/Problem"}
        "503": {description: "the job failed (deadline, drain): its problem", $ref: "#/components/responses/Problem"}
  /:
    get:
      summary: The upload page (HTML; its CSS and JavaScript files are served beside it)
      operationId: uploadPage
      security: []
      responses:
        "200": {description: the page, content: {text/html: {schema: {type: string}}}}
        "404": {$ref: "#/components/responses/Problem"}
  /healthz:
    get:
      summary: The process is alive
      operationId: health
      security: []
      responses:
        "200": {description: alive, content: {application/json: {schema: {type: object}}}}
  /readyz:
    get:
      summary: The renderer is initialised and the server is not stopping
      operationId: ready
      security: []
      responses:
        "200": {description: ready, content: {application/json: {schema: {type: object}}}}
        "503": {$ref: "#/components/responses/Problem"}
  /v1/info:
    get:
      summary: Device, driver, limits, environments and option values
      operationId: info
      responses:
        "200": {description: info, content: {application/json: {schema: {type: object}}}}
        "401": {$ref: "#/components/responses/Unauthorized"}
  /metrics:
    get:
      summary: Prometheus metrics, text format 0.0.4 (docs/observability.md)
      operationId: metrics
      responses:
        "200": {description: metrics, content: {text/plain: {schema: {type: string}}}}
        "401": {$ref: "#/components/responses/Unauthorized"}
security:
  - {}
  - bearer: []
components:
  securitySchemes:
    bearer:
      type: http
      scheme: bearer
      description: |
        Only when the server runs with --auth-tokens-file: every route but /healthz, /readyz, the
        upload page's files and (unless --auth-metrics true) /metrics then needs
        `Authorization: Bearer <token>`, else 401 with WWW-Authenticate.
  parameters:
    JobId:
      name: id
      in: path
      required: true
      description: The job's id (32 hex digits, 128 random bits), from the Location of its 202.
      schema: {type: string}
  headers:
    ETag:
      description: 'Strong entity tag: "<SHA-256 of the request''s content key, 64 hex digits>"'
      schema: {type: string}
    VaryAccept:
      description: "`Accept`, on every answer to `format=auto` (the format depends on it); absent otherwise."
      schema: {type: string, enum: [Accept]}
  requestBodies:
    Upload:
      description: The glTF asset (GLB, .gltf, or multipart with its files and an environment map).
      required: true
      content:
        model/gltf-binary:
          schema: {type: string, format: binary}
        model/gltf+json:
          schema: {type: string}
          example: '{"asset":{"version":"2.0"},"materials":[{"name":"gold","pbrMetallicRoughness":{"baseColorFactor":[1,0.77,0.34,1],"metallicFactor":1,"roughnessFactor":0.3}}]}'
        multipart/form-data:
          schema:
            type: object
            required: [gltf]
            properties:
              gltf: {type: string, format: binary, description: the .gltf or .glb}
              environment: {type: string, format: binary, description: an equirectangular .hdr or .exr}
            additionalProperties:
              type: string
              format: binary
              description: an external resource; its filename equals its relative uri in the glTF
  responses:
    Unauthorized:
      description: No or a wrong bearer token (only with --auth-tokens-file).
      headers:
        WWW-Authenticate:
          description: 'Bearer realm="swatchd", with error="invalid_token" when a token was wrong'
          schema: {type: string}
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
    Problem:
      description: RFC 9457 problem details
      content:
        application/problem+json:
          schema: {$ref: "#/components/schemas/Problem"}
  schemas:
    Problem:
      type: object
      required: [type, title, status, code, detail]
      properties:
        type: {type: string}
        title: {type: string}
        status: {type: integer}
        code:
          type: string
          enum: [malformed_option, malformed_upload, length_required, payload_too_large, uri_too_long,
                 range_not_satisfiable, unsupported_media_type, invalid_option, invalid_gltf,
                 unsafe_uri, missing_resource, unsupported_extension, limit_exceeded,
                 strict_warning, not_found, busy, not_ready, render_failed, internal,
                 worker_crashed, worker_memory_limit, deadline_exceeded, unauthorized,
                 method_not_allowed, job_not_done, job_cancelled]
        detail: {type: string, description: "names the field, the value and the rule"}
        field: {type: string, description: the query parameter or multipart part}
        pointer: {type: string, description: RFC 6901 JSON pointer into the uploaded glTF}
        request_id: {type: string, description: "the X-Request-Id of the answer (the client's when sane, else made by the server)"}
      example:
        type: https://swatchd.dev/problems/invalid_option
        title: Invalid option
        status: 422
        code: invalid_option
        detail: "ior: '0.5' is not a valid index of refraction: KHR_materials_ior allows 0 (the infinite-IOR mode) or finite values >= 1"
        field: ior
    Job:
      type: object
      required: [id, status, progress, created]
      properties:
        id: {type: string}
        status: {type: string, enum: [queued, running, done, failed, cancelled]}
        progress:
          type: object
          required: [done, total]
          properties:
            done: {type: integer, description: swatches rendered}
            total: {type: [integer, "null"], description: "swatches of the job; null until known (it is known once rendered)"}
        created: {type: string, format: date-time}
        started: {type: string, format: date-time}
        finished: {type: string, format: date-time}
        result: {type: string, description: "done: the path of the result"}
        problem: {$ref: "#/components/schemas/Problem"}
      example:
        id: 3f9c1d7e5a2b4c6d8e0f1a2b3c4d5e6f
        status: done
        progress: {done: 4, total: 4}
        created: "2026-12-20T16:40:00.120Z"
        started: "2026-12-20T16:40:00.125Z"
        finished: "2026-12-20T16:40:01.410Z"
        result: /v1/jobs/3f9c1d7e5a2b4c6d8e0f1a2b3c4d5e6f/result
    Warning:
      type: object
      required: [code, detail]
      properties:
        code: {type: string}
        detail: {type: string}
        pointer: {type: string}
    Manifest:
      type: object
      properties:
        grid:
          type: object
          properties:
            rows: {type: integer}
            columns: {type: integer}
            cell_size: {type: integer}
        options: {type: object}
        warnings: {type: array, items: {$ref: "#/components/schemas/Warning"}}
        swatches:
          type: array
          items:
            type: object
            properties:
              row: {type: integer}
              column: {type: integer}
              material:
                type: object
                properties:
                  index: {type: integer}
                  name: {type: string}
              ior: {type: number, description: "0 = infinite-IOR mode"}
              ior_mode: {type: string, enum: [finite, infinite]}
              f0: {type: number, description: "((ior-1)/(ior+1))^2, 1 in the infinite mode"}
              warnings: {type: array, items: {$ref: "#/components/schemas/Warning"}}
              variant: {type: string, description: "The shader variant (feature set) the swatch rendered with, e.g. FEATURE_TRANSMISSION,FEATURE_VOLUME; empty for a plain material."}
              transmission_truncated: {type: number, description: "Split sum, transmissive materials: the largest per-pixel radiance a white furnace would lose to the truncated interior bounces (see the bounces option); 0 otherwise."}
              samples_taken: {type: integer, description: "Monte Carlo: samples per pixel this swatch took (with a target error each swatch stops on its own)."}
              std_error: {type: number, description: "Monte Carlo: the RMS over its pixels of the relative standard error of the pixel means (0 with one batch)."}
              image:
                type: object
                properties:
                  media_type: {type: string}
                  base64: {type: string}
