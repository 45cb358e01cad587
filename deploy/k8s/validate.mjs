// Validates the manifests against Kubernetes' own OpenAPI schemas (the npm package
// kubernetes-models, which compiles them): types, required fields and enumerations; a field the
// schema does not know is not caught. Run by validate-manifests.
import fs from "fs";
import yaml from "js-yaml";
import { StatefulSet, Deployment } from "kubernetes-models/apps/v1";
import { Service } from "kubernetes-models/v1";
const kinds = { "apps/v1 StatefulSet": StatefulSet, "apps/v1 Deployment": Deployment, "v1 Service": Service };
let failed = 0;
for (const file of process.argv.slice(2)) {
  for (const doc of yaml.loadAll(fs.readFileSync(file, "utf8"))) {
    const Model = kinds[`${doc.apiVersion} ${doc.kind}`];
    if (!Model) { console.log(`${file}: ${doc.apiVersion} ${doc.kind}: no schema here`); failed = 1; continue; }
    try { new Model(doc).validate(); console.log(`${file}: ${doc.kind} ${doc.metadata.name}: valid`); }
    catch (e) { console.log(`${file}: ${doc.kind} ${doc.metadata.name}: ${e.message}`); failed = 1; }
  }
}
process.exit(failed);
