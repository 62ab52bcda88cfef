// The study list of a server (protocol 3, codec/study_list.h) as a radiologist expects it: one
// row per series with patient, id, study date, modality, study and series descriptions and
// file count; sortable by any column, filtered by a text that any column may contain. The
// chosen row opens the series (by its UID) or the server's volume file (by its index).
#pragma once

#include <QDialog>
#include <vector>

#include "codec/study_list.h"

class QLineEdit;
class QSortFilterProxyModel;
class QStandardItemModel;
class QTableView;

namespace ui {

class StudyDialog : public QDialog {
  Q_OBJECT

 public:
  StudyDialog(const std::vector<codec::StudyEntry>& studies, QWidget* parent = nullptr);
  // Rows shown after the filter.
  int visibleRows() const;
  void setFilter(const QString& text);
  // Selects the row shown at `row` (after the filter and sorting).
  void select(int row);
  void sortBy(int column, Qt::SortOrder order);
  // The selected series: its UID (empty for a volume file) and index (-1 for a PACS series).
  // False when nothing is selected.
  bool chosen(std::string* seriesUid, int* volumeIndex) const;
  QString cell(int row, int column) const;  // as shown

 private:
  std::vector<codec::SeriesEntry> series_;  // by source row
  QStandardItemModel* model_;
  QSortFilterProxyModel* proxy_;
  QTableView* table_;
  QLineEdit* filter_;
};

}  // namespace ui
