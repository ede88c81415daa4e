/**
 * @class   vtkChainMailTissueTable
 * @brief   tissue label -> material of a ChainMail object
 *
 * Each tissue has a label (> 0; label 0 is "not part of the object"), a name, a colour,
 * deformation limits (compression, stretch, shear: ratios of the rest length, per lattice
 * axis), an elastic range (the dead zone of relaxation, the same kind of ratios, inside the
 * limits: 1, 1, 0 is fully elastic, equal to the limits is fully plastic) and a relaxation
 * rate in [0, 1].
 *
 * The JSON form, which scripts rely on:
 *
 *     {"tissues": [{"label": 1, "name": "soft tissue", "color": [0.9, 0.6, 0.5],
 *                   "compression": 0.8, "stretch": 1.2, "shear": 0.1,
 *                   "elastic_compression": 1.0, "elastic_stretch": 1.0,
 *                   "elastic_shear": 0.0, "relaxation": 0.5}]}
 *
 * Each ratio is a number or an [i, j, k] triple; "visible" (true or false, default true) says
 * whether views draw the tissue; "anchored" (true or false, default false) pins every element
 * of the tissue (bone attached to the body: vtkChainMailFilter adds them to its pins);
 * "tear_stretch" (a number above every stretch ratio; absent: never tears) makes the tissue
 * tear where a move demands more of a link (see vtkChainMailLattice::Cut). Only
 * "label" is required; missing keys
 * take the defaults of Tissue below, unknown keys are ignored.
 */

#ifndef vtkChainMailTissueTable_h
#define vtkChainMailTissueTable_h

#include "ChainMailDeformationModule.h" // For export macro
#include "vtkObject.h"

#include <string> // For std::string
#include <vector> // For std::vector

class CHAINMAILDEFORMATION_EXPORT vtkChainMailTissueTable : public vtkObject
{
public:
  static vtkChainMailTissueTable* New();
  vtkTypeMacro(vtkChainMailTissueTable, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  struct Tissue
  {
    int Label = 1;
    std::string Name;
    double Color[3] = { 0.8, 0.8, 0.8 };
    double Compression[3] = { 0.8, 0.8, 0.8 };
    double Stretch[3] = { 1.2, 1.2, 1.2 };
    double Shear[3] = { 0.1, 0.1, 0.1 };
    double ElasticCompression[3] = { 1, 1, 1 };
    double ElasticStretch[3] = { 1, 1, 1 };
    double ElasticShear[3] = { 0, 0, 0 };
    double Relaxation = 0.5;
    // Drawn in 3D views (JSON "visible", ITK-SNAP's VIS column); a hidden tissue still
    // deforms, like the air around a scanned head.
    bool Visible = true;
    // Every element of the tissue is pinned (JSON "anchored"): the skull under a scalp.
    bool Anchored = false;
    // Tearing (JSON "tear_stretch"): a link of this tissue held at its stretch limit breaks
    // once a move demands more than this ratio of its rest length (> every stretch); 0, the
    // default, never tears. A link between two tissues tears at the mean where both tear.
    double TearStretch = 0.0;
  };

  /**
   * What is wrong with a tissue, kept apart until it is shown: the field ("compression",
   * "relaxation", "color", "label"), its lattice axis (0..2, -1 for none), the value and the
   * rule it breaks ("in (0, 1]").
   */
  struct Problem
  {
    std::string Field;
    int Axis = -1;
    double Value = 0.0;
    std::string Rule;
    /** The problem without the tissue: "compression along i is 0, must be in (0, 1]". */
    std::string Describe() const;
  };

  /** Check a tissue; false with `problem` set at its first broken rule. */
  static bool Check(const Tissue& tissue, Problem& problem);

  /**
   * Check a tissue; on failure `why` names the label and the field (Check's problem, formatted
   * with the tissue's label and name).
   */
  static bool Validate(const Tissue& tissue, std::string& why);

  /** Add a tissue or replace the one with its label. Returns false if it is invalid. */
  bool SetTissue(const Tissue& tissue);
  bool RemoveTissue(int label);
  void RemoveAllTissues();
  int GetNumberOfTissues() const { return static_cast<int>(this->Tissues.size()); }
  const Tissue& GetTissue(int index) const { return this->Tissues[index]; }
  /** The tissue with `label`, or nullptr. */
  const Tissue* FindTissue(int label) const;

  ///@{
  /** Read or parse the JSON form; on failure the table is unchanged and GetLastError says why. */
  bool ReadJSON(const std::string& path);
  bool ParseJSON(const std::string& text);
  ///@}

  /** Write the JSON form (through a temporary file, renamed into place). */
  bool WriteJSON(const std::string& path) const;
  std::string ToJSON() const;

  ///@{
  /**
   * The ITK-SNAP label description format, for names and colours: one
   * `IDX R G B A VIS MSH "LABEL"` line per label (colour 0-255, alpha 0-1, visibility and
   * mesh flags 0/1), '#' lines are comments. Parsing sets the name and colour of each
   * listed label > 0 and its visibility from VIS (label 0, ITK-SNAP's "Clear Label", is
   * skipped), adding a tissue with
   * the default material for a label the table lacks; materials of existing tissues stay.
   * A bad line fails naming its number and the problem, and leaves the table unchanged.
   * Writing emits label 0 and every tissue (through a temporary file, renamed into place).
   * The format has no column for "anchored": writing lists the anchored labels in a comment
   * line `# ChainMail anchored: L1 L2 ...` (ITK-SNAP skips it), and parsing a file with that
   * line sets each listed tissue's Anchored flag and clears it for the other listed labels; a
   * file without it (one ITK-SNAP saved) leaves the flags as they are.
   */
  bool ReadITKSnapLabels(const std::string& path);
  bool ParseITKSnapLabels(const std::string& text);
  bool WriteITKSnapLabels(const std::string& path) const;
  std::string ToITKSnapLabels() const;
  ///@}

  const std::string& GetLastError() const { return this->LastError; }
  /**
   * After a failed ReadJSON: what is wrong with the file, without its name (GetLastError()
   * is "PATH: reason"), for callers that name the file their own way.
   */
  const std::string& GetLastErrorReason() const { return this->LastErrorReason; }

  /**
   * What the last successful ParseJSON / ReadJSON accepted but ignored: each unknown key of a
   * tissue (kept for tables of later versions; a misspelt "anchor" would otherwise pass
   * unseen). Keys starting with '_' are comments and not reported.
   */
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkChainMailTissueTable();
  ~vtkChainMailTissueTable() override;

  std::vector<Tissue> Tissues;
  mutable std::string LastError;
  std::string LastErrorReason;
  std::vector<std::string> Warnings;

private:
  vtkChainMailTissueTable(const vtkChainMailTissueTable&) = delete;
  void operator=(const vtkChainMailTissueTable&) = delete;

  // Both writers: through vtkChainMailOutputFile, LastError set on failure.
  bool WriteText(const std::string& path, const std::string& text) const;
};

#endif
